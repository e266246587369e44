//! A speed limit along the path, v_max(s): piecewise constant, each cap tagged with the
//! constraint that set it ([`Binding`]), lowered by cuts ([`Cut`]) and collected from a dry
//! run's ticks on equal bins ([`CapBins`]). `local.rs` plans the time-optimal motion under it.
//!
//! Every constraint that depends on the position along the path becomes caps here: the scan's
//! angular speed (ω_max / |dR/ds|), each joint's speed (q̇_max / |dq/ds|), the rotary's and the
//! track's in linked mode, the pulser's rate. Units: mm along the path, mm/s.

use super::ProfileError;

/// The constraint that set a cap of a [`SpeedLimit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Binding {
    /// The motion's own speed limit v (`max_velocity_mm_s`).
    PathSpeed,
    /// The tool's angular speed limit (a scan's `max_angular_velocity_deg_s`).
    AngularSpeed,
    /// Joint `i`'s (0-based) speed limit, through |dq_i/ds|.
    JointSpeed(u8),
    /// Joint `i`'s (0-based) acceleration limit, found on the ticks and lowered locally.
    JointAcceleration(u8),
    /// The track's speed or acceleration limit.
    Track,
    /// The rotary's speed or acceleration limit.
    Rotary,
    /// The pulser's rate (`[cscan] max_prf_hz`).
    Pulser,
}

impl serde::Serialize for Binding {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.name())
    }
}

impl Binding {
    /// The constraint as the summary names it: "path-speed", "angular-speed", "J1-speed", ….
    pub fn name(&self) -> String {
        match self {
            Binding::PathSpeed => "path-speed".to_string(),
            Binding::AngularSpeed => "angular-speed".to_string(),
            Binding::JointSpeed(i) => format!("J{}-speed", i + 1),
            Binding::JointAcceleration(i) => format!("J{}-acceleration", i + 1),
            Binding::Track => "track".to_string(),
            Binding::Rotary => "rotary".to_string(),
            Binding::Pulser => "pulser".to_string(),
        }
    }

    /// The constraint in words, for warnings and the verdict: "the rotary's speed or
    /// acceleration limit", "J5's speed limit", ….
    pub fn what(&self) -> String {
        match self {
            Binding::PathSpeed => "the probe's speed limit".to_string(),
            Binding::AngularSpeed => "the tool's angular speed limit".to_string(),
            Binding::JointSpeed(i) => format!("J{}'s speed limit", i + 1),
            Binding::JointAcceleration(i) => format!("J{}'s acceleration limit", i + 1),
            Binding::Track => "the track's speed or acceleration limit".to_string(),
            Binding::Rotary => "the rotary's speed or acceleration limit".to_string(),
            Binding::Pulser => "the pulser's rate (cscan.max_prf_hz)".to_string(),
        }
    }
}

/// A speed limit along the path: cap `caps_mm_s[i]` on [`nodes_mm[i]`, `nodes_mm[i + 1]`],
/// nodes from 0 to the path length L.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedLimit {
    nodes_mm: Vec<f64>,
    caps_mm_s: Vec<f64>,
    bindings: Vec<Binding>,
}

/// Most intervals of a [`SpeedLimit`]: a bound on the memory a plan can ask for (24 bytes
/// each); a finer limit is merged by [`SpeedLimit::coarsened`], keeping each merged run's
/// lowest cap, which can only slow the motion.
pub const MAX_INTERVALS: usize = 1 << 16;

impl SpeedLimit {
    /// The limit `v_mm_s` over the whole path [0, `length_mm`].
    ///
    /// # Errors
    /// A length or speed that is not finite and > 0.
    pub fn uniform(length_mm: f64, v_mm_s: f64) -> Result<SpeedLimit, ProfileError> {
        SpeedLimit::new(vec![0.0, length_mm], vec![v_mm_s], vec![Binding::PathSpeed])
    }

    /// A limit from its nodes (0 = s_0 < s_1 < … < s_m = L, mm) and its m caps (mm/s) with the
    /// constraint that set each.
    ///
    /// # Errors
    /// Nodes that do not start at 0 or do not increase strictly, caps that are not finite
    /// and > 0, lengths that disagree, or more than [`MAX_INTERVALS`] intervals.
    pub fn new(
        nodes_mm: Vec<f64>,
        caps_mm_s: Vec<f64>,
        bindings: Vec<Binding>,
    ) -> Result<SpeedLimit, ProfileError> {
        let bad = |value: f64| ProfileError::NotPositive {
            name: "speed limit along the path (mm/s)",
            value,
        };
        if caps_mm_s.is_empty()
            || nodes_mm.len() != caps_mm_s.len() + 1
            || bindings.len() != caps_mm_s.len()
            || caps_mm_s.len() > MAX_INTERVALS
        {
            return Err(bad(caps_mm_s.len() as f64));
        }
        if nodes_mm[0] != 0.0 {
            return Err(ProfileError::NotPositive {
                name: "first node of the speed limit (must be 0 mm)",
                value: nodes_mm[0],
            });
        }
        for w in nodes_mm.windows(2) {
            if w[1].is_nan() || w[1] <= w[0] || !w[1].is_finite() {
                return Err(ProfileError::NotPositive {
                    name: "interval of the speed limit (mm)",
                    value: w[1] - w[0],
                });
            }
        }
        if let Some(&c) = caps_mm_s.iter().find(|c| !(c.is_finite() && **c > 0.0)) {
            return Err(bad(c));
        }
        Ok(SpeedLimit {
            nodes_mm,
            caps_mm_s,
            bindings,
        })
    }

    /// The path length L, mm.
    pub fn length_mm(&self) -> f64 {
        self.nodes_mm[self.nodes_mm.len() - 1]
    }

    /// The nodes s_0 = 0 … s_m = L, mm.
    pub fn nodes_mm(&self) -> &[f64] {
        &self.nodes_mm
    }

    /// The caps, mm/s, one per interval.
    pub fn caps_mm_s(&self) -> &[f64] {
        &self.caps_mm_s
    }

    /// The constraint that set each cap.
    pub fn bindings(&self) -> &[Binding] {
        &self.bindings
    }

    /// The interval holding `s_mm` (the last for s ≥ L, the first for s ≤ 0).
    pub fn interval_at(&self, s_mm: f64) -> usize {
        let i = self.nodes_mm.partition_point(|&n| n <= s_mm);
        i.saturating_sub(1).min(self.caps_mm_s.len() - 1)
    }

    /// The cap at `s_mm`, mm/s.
    pub fn cap_at(&self, s_mm: f64) -> f64 {
        self.caps_mm_s[self.interval_at(s_mm)]
    }

    /// Lowers the cap to at most `cap_mm_s` (tagged `binding`) on [`s0_mm`, `s1_mm`],
    /// splitting the intervals at its ends; caps already lower stay. See [`SpeedLimit::lowered`].
    pub fn lower(&mut self, s0_mm: f64, s1_mm: f64, cap_mm_s: f64, binding: Binding) {
        *self = self.lowered(&[Cut {
            from_mm: s0_mm,
            to_mm: s1_mm,
            cap_mm_s,
            binding,
        }]);
    }

    /// The limit with every cut applied: the intervals split at the cuts' ends (clamped to
    /// [0, L]), each capped at the least of its own cap and those of the cuts that cover it.
    /// A cut whose cap is not finite and > 0, or whose range is empty or not finite, is
    /// ignored (the caller's measure found nothing to limit). O(m + cuts + covered intervals).
    pub fn lowered(&self, cuts: &[Cut]) -> SpeedLimit {
        let l = self.length_mm();
        let valid: Vec<Cut> = cuts
            .iter()
            .filter(|c| c.cap_mm_s.is_finite() && c.cap_mm_s > 0.0)
            .filter(|c| c.from_mm.is_finite() && c.to_mm.is_finite())
            .map(|c| Cut {
                from_mm: c.from_mm.min(c.to_mm).clamp(0.0, l),
                to_mm: c.from_mm.max(c.to_mm).clamp(0.0, l),
                ..*c
            })
            .filter(|c| c.to_mm > c.from_mm)
            .collect();
        if valid.is_empty() {
            return self.clone();
        }
        let mut ends: Vec<f64> = valid.iter().flat_map(|c| [c.from_mm, c.to_mm]).collect();
        ends.sort_by(f64::total_cmp);
        // merge the old nodes with the cuts' ends
        let mut nodes = Vec::with_capacity(self.nodes_mm.len() + ends.len());
        let (mut i, mut j) = (0, 0);
        while i < self.nodes_mm.len() || j < ends.len() {
            let next = match (self.nodes_mm.get(i), ends.get(j)) {
                (Some(&a), Some(&b)) if b < a => {
                    j += 1;
                    b
                }
                (Some(&a), _) => {
                    i += 1;
                    a
                }
                (None, Some(&b)) => {
                    j += 1;
                    b
                }
                (None, None) => break,
            };
            if nodes.last().is_none_or(|&last: &f64| next > last) {
                nodes.push(next);
            }
        }
        let mut caps = Vec::with_capacity(nodes.len() - 1);
        let mut bindings = Vec::with_capacity(nodes.len() - 1);
        for w in nodes.windows(2) {
            let k = self.interval_at(0.5 * (w[0] + w[1]));
            caps.push(self.caps_mm_s[k]);
            bindings.push(self.bindings[k]);
        }
        for c in &valid {
            let first = nodes.partition_point(|&n| n <= c.from_mm).saturating_sub(1);
            let last = nodes.partition_point(|&n| n < c.to_mm);
            for k in first..last.min(caps.len()) {
                if c.cap_mm_s < caps[k] {
                    caps[k] = c.cap_mm_s;
                    bindings[k] = c.binding;
                }
            }
        }
        SpeedLimit {
            nodes_mm: nodes,
            caps_mm_s: caps,
            bindings,
        }
    }

    /// The same limit with every cap × `factor` (a uniform slowing of the motion under it).
    pub fn scaled(&self, factor: f64) -> SpeedLimit {
        SpeedLimit {
            nodes_mm: self.nodes_mm.clone(),
            caps_mm_s: self.caps_mm_s.iter().map(|c| c * factor).collect(),
            bindings: self.bindings.clone(),
        }
    }

    /// The same limit with runs of neighbouring intervals merged until at most `max` remain,
    /// each merged interval taking its run's lowest cap (and that cap's binding): never
    /// faster than `self`.
    pub fn coarsened(&self, max: usize) -> SpeedLimit {
        let m = self.caps_mm_s.len();
        let max = max.max(1);
        if m <= max {
            return self.clone();
        }
        let run = m.div_ceil(max);
        let mut nodes = Vec::with_capacity(m / run + 2);
        let mut caps = Vec::with_capacity(m / run + 1);
        let mut bindings = Vec::with_capacity(m / run + 1);
        nodes.push(0.0);
        for start in (0..m).step_by(run) {
            let end = (start + run).min(m);
            let (mut c, mut b) = (f64::INFINITY, Binding::PathSpeed);
            for i in start..end {
                if self.caps_mm_s[i] < c {
                    c = self.caps_mm_s[i];
                    b = self.bindings[i];
                }
            }
            nodes.push(self.nodes_mm[end]);
            caps.push(c);
            bindings.push(b);
        }
        SpeedLimit {
            nodes_mm: nodes,
            caps_mm_s: caps,
            bindings,
        }
    }

    /// The same limit with neighbouring intervals of equal cap and binding merged into one
    /// (the pass is the same, with fewer pieces).
    pub fn merged(&self) -> SpeedLimit {
        let mut nodes = vec![0.0];
        let mut caps: Vec<f64> = Vec::new();
        let mut bindings: Vec<Binding> = Vec::new();
        for (i, (&c, &b)) in self.caps_mm_s.iter().zip(&self.bindings).enumerate() {
            let end = self.nodes_mm[i + 1];
            match (caps.last(), bindings.last()) {
                (Some(&lc), Some(&lb)) if lc == c && lb == b => {
                    if let Some(n) = nodes.last_mut() {
                        *n = end;
                    }
                }
                _ => {
                    nodes.push(end);
                    caps.push(c);
                    bindings.push(b);
                }
            }
        }
        SpeedLimit {
            nodes_mm: nodes,
            caps_mm_s: caps,
            bindings,
        }
    }
}

/// A cap on a stretch of the path: at most `cap_mm_s` on [`from_mm`, `to_mm`], set by
/// `binding`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut {
    /// Start of the stretch, mm along the path.
    pub from_mm: f64,
    /// End of the stretch, mm along the path.
    pub to_mm: f64,
    /// The speed limit on it, mm/s.
    pub cap_mm_s: f64,
    /// The constraint that sets it.
    pub binding: Binding,
}

/// A speed limit along [0, L] collected on equal bins (the lowest cap seen in each), so that
/// a dry run of N ticks needs O(min(N, [`MAX_INTERVALS`])) memory.
#[derive(Debug, Clone, PartialEq)]
pub struct CapBins {
    length_mm: f64,
    caps_mm_s: Vec<f64>,
    bindings: Vec<Binding>,
}

impl CapBins {
    /// `count` bins over [0, `length_mm`], none capped yet (at most [`MAX_INTERVALS`]).
    pub fn new(length_mm: f64, count: u64) -> CapBins {
        let n = (count.clamp(1, MAX_INTERVALS as u64)) as usize;
        CapBins {
            length_mm,
            caps_mm_s: vec![f64::INFINITY; n],
            bindings: vec![Binding::PathSpeed; n],
        }
    }

    fn bin(&self, s_mm: f64) -> usize {
        let n = self.caps_mm_s.len();
        let x = (s_mm / self.length_mm * n as f64).floor();
        if x.is_nan() || x < 0.0 {
            0
        } else {
            (x as usize).min(n - 1)
        }
    }

    /// Lowers every bin that [`s0_mm`, `s1_mm`] meets to at most `cap_mm_s`; a cap that is not
    /// finite and > 0 is ignored.
    pub fn lower(&mut self, s0_mm: f64, s1_mm: f64, cap_mm_s: f64, binding: Binding) {
        if !(cap_mm_s.is_finite() && cap_mm_s > 0.0) {
            return;
        }
        let (i, j) = (self.bin(s0_mm.min(s1_mm)), self.bin(s0_mm.max(s1_mm)));
        for k in i..=j {
            if cap_mm_s < self.caps_mm_s[k] {
                self.caps_mm_s[k] = cap_mm_s;
                self.bindings[k] = binding;
            }
        }
    }

    /// True when no bin was capped.
    pub fn is_empty(&self) -> bool {
        self.caps_mm_s.iter().all(|c| c.is_infinite())
    }

    /// The capped bins as cuts, for [`SpeedLimit::lowered`].
    pub fn cuts(&self) -> Vec<Cut> {
        let n = self.caps_mm_s.len();
        let width = self.length_mm / n as f64;
        (0..n)
            .filter(|&k| self.caps_mm_s[k].is_finite())
            .map(|k| Cut {
                from_mm: k as f64 * width,
                to_mm: if k + 1 == n {
                    self.length_mm
                } else {
                    (k + 1) as f64 * width
                },
                cap_mm_s: self.caps_mm_s[k],
                binding: self.bindings[k],
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarsening_never_raises_a_cap() {
        let nodes: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.1).collect();
        let caps: Vec<f64> = (0..1000)
            .map(|i| 50.0 + (i as f64 * 0.37).sin() * 40.0)
            .collect();
        let limit = SpeedLimit::new(nodes, caps, vec![Binding::JointSpeed(2); 1000]).unwrap();
        let coarse = limit.coarsened(7);
        assert!(coarse.caps_mm_s().len() <= 7);
        for i in 0..1000 {
            let s = (i as f64 + 0.5) * 0.1;
            assert!(coarse.cap_at(s) <= limit.cap_at(s));
        }
        assert_eq!(coarse.length_mm(), limit.length_mm());
    }
}
