//! The slowdown's test for a step in the tool's orientation, which both rules that slow a line
//! for its angular speed run after every round (the whole-line rule of `line.rs`, the local
//! rule of `line_slowdown.rs`).
//!
//! On a smooth surface the tool's angular speed ω at a place is proportional to the probe's
//! speed v there (ω = v·|dR/ds|), so slowing a line by a factor f slows its turning by f too.
//! Where the fitted surface has a kink or a fold the orientation changes by nearly a step
//! within one tick, whatever the speed: slowing barely slows the turning, and no speed keeps
//! the limit. The test compares the round just planned with a *reference* round: once the
//! rounds since the reference have cut the speed to a fraction f < `step_speed_cut` of its
//! (the cut is then large enough to judge), ω must have dropped to at most √f of the
//! reference's ω (half, in ratio, of the proportional drop), or it is a step. A round judged
//! smooth becomes the new reference; a round whose cut is too small to judge leaves the
//! reference as it is, so that many small cuts (ω just above its limit) add up to one judged
//! cut (judged round by round, a fold within 4/3 of the limit was never found: each round cut
//! by ω_max/ω ≥ 0.75).

/// Once the slowdown rounds since the last one judged have cut the planned speed v to a
/// fraction f < this of that round's, the angular speed must have dropped to at most √f of its
/// value there: half, in ratio, of the proportional drop a smooth surface gives (there ω ∝ v,
/// and a round lands within 1 % of the limit in every case looked at, so the test passes).
/// Otherwise the orientation changes by nearly a step (a kink or fold in the fitted surface),
/// which no speed fixes, and the line is refused. Without it such lines were slowed round after
/// round: 10.7 million ticks and 12 s for a 195 mm line whose angular speed stayed at
/// 112 deg/s while the speed halved each round, 93 million ticks and 45 s for another (fuzzed
/// scans, docs/hardening.md, finding 11).
pub(crate) const STEP_SPEED_CUT: f64 = 0.75;

/// What the step test makes of one round.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Judgement {
    /// The rounds since the reference cut the speed too little to tell (f ≥ the cut judged),
    /// or the round is within the limit: the reference stays.
    NotJudged,
    /// The angular speed dropped as a smooth surface's does: this round is the new reference.
    Smooth,
    /// Slowing did not slow the turning: a kink or fold. `from_rad_s` is the reference
    /// round's angular speed, rad/s.
    Step {
        /// The angular speed of the reference round, rad/s.
        from_rad_s: f64,
    },
}

/// The step test's reference round: its largest angular speed (rad/s) and what the caller needs
/// to tell the speed there (the whole-line rule keeps the planned speed, the local rule the
/// profile, to read the speed at the place of a later round's worst tick).
#[derive(Debug, Clone)]
pub(crate) struct StepTest<R> {
    step_speed_cut: f64,
    w_rad_s: f64,
    reference: R,
}

impl<R> StepTest<R> {
    /// A test whose first reference is the full-speed round: angular speed `w_rad_s`, rad/s.
    /// `step_speed_cut` is the fraction below which a cut is judged ([`STEP_SPEED_CUT`]).
    pub(crate) fn new(step_speed_cut: f64, w_rad_s: f64, reference: R) -> StepTest<R> {
        StepTest {
            step_speed_cut,
            w_rad_s,
            reference,
        }
    }

    /// The reference round's data, for the caller to compute the next `f`.
    pub(crate) fn reference(&self) -> &R {
        &self.reference
    }

    /// Judges a round whose planned speed is `f` times the reference's (at the place of the
    /// round's worst tick; f ≤ 1, a NaN is never judged) and whose largest angular speed is
    /// `w_rad_s` against the limit `limit_rad_s` (rad/s). A round within the limit is never a
    /// step; a round judged smooth becomes the reference (`this_round` gives its data, called
    /// only then).
    pub(crate) fn judge(
        &mut self,
        f: f64,
        w_rad_s: f64,
        limit_rad_s: f64,
        this_round: impl FnOnce() -> R,
    ) -> Judgement {
        // written so that a NaN f is not judged
        let judged = f < self.step_speed_cut;
        if !judged {
            return Judgement::NotJudged;
        }
        if w_rad_s > limit_rad_s && w_rad_s > f.sqrt() * self.w_rad_s {
            return Judgement::Step {
                from_rad_s: self.w_rad_s,
            };
        }
        self.w_rad_s = w_rad_s;
        self.reference = this_round();
        Judgement::Smooth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test from a full-speed round at 4 rad/s, its reference the round's number.
    fn test() -> StepTest<u32> {
        StepTest::new(0.75, 4.0, 0)
    }

    #[test]
    fn a_cut_too_small_to_judge_keeps_the_reference() {
        let mut t = test();
        // f = 0.75 exactly is not below the cut; nor is a NaN
        for f in [1.0, 0.9, 0.75, f64::NAN] {
            assert_eq!(t.judge(f, 4.0, 1.0, || 7), Judgement::NotJudged, "{f}");
        }
        assert_eq!(*t.reference(), 0);
        // the reference's ω is still 4: a step is measured from it
        assert_eq!(
            t.judge(0.25, 3.0, 1.0, || 8),
            Judgement::Step { from_rad_s: 4.0 }
        );
    }

    #[test]
    fn a_step_is_a_judged_cut_whose_turning_drops_less_than_its_square_root() {
        // f = 0.25: √f·4 = 2 rad/s is the most a smooth surface's round may turn
        let limit = 1.0;
        assert_eq!(
            test().judge(0.25, 2.0 + 1e-12, limit, || 1),
            Judgement::Step { from_rad_s: 4.0 }
        );
        let mut t = test();
        assert_eq!(t.judge(0.25, 2.0, limit, || 1), Judgement::Smooth);
        assert_eq!(*t.reference(), 1);
        // the new reference's ω is 2: a later cut of 0.5 may leave 2·√0.5
        let w = 2.0 * 0.5f64.sqrt();
        assert_eq!(
            t.judge(0.5, w * (1.0 + 1e-12), limit, || 2),
            Judgement::Step { from_rad_s: 2.0 }
        );
        assert_eq!(t.judge(0.5, w, limit, || 2), Judgement::Smooth);
        assert_eq!(*t.reference(), 2);
    }

    #[test]
    fn a_round_within_the_limit_is_never_a_step() {
        // ω = 3 did not drop at all, but it is within a limit of 3 (and the reference moves)
        let mut t = test();
        assert_eq!(t.judge(0.25, 3.0, 3.0, || 5), Judgement::Smooth);
        assert_eq!(*t.reference(), 5);
        assert_eq!(
            test().judge(0.25, 3.0, 3.0 - 1e-12, || 5),
            Judgement::Step { from_rad_s: 4.0 }
        );
    }

    #[test]
    fn the_cut_judged_is_the_one_given() {
        let mut t = StepTest::new(0.5, 4.0, 0);
        assert_eq!(t.judge(0.6, 4.0, 1.0, || 1), Judgement::NotJudged);
        assert_eq!(
            t.judge(0.4, 4.0, 1.0, || 1),
            Judgement::Step { from_rad_s: 4.0 }
        );
    }
}
