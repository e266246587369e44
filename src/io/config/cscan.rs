//! `[cscan]` of a scan config (docs/cscan.md): the acquisition grid. Every value is
//! checked here, each error naming its key (`cscan.pitch_mm`, …).

use serde::{Deserialize, Serialize};

use super::error::{ConfigError, KeyErrors};

/// Largest overlap fraction accepted: at 0.9 neighbouring lines are a tenth of a beam apart.
pub const MAX_OVERLAP: f64 = 0.9;

/// `[cscan]` as written in the TOML.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CscanConfig {
    /// One pulse every this much of the beam's path on the surface, mm (> 0).
    pub pitch_mm: f64,
    /// The beam's footprint on the surface at the standoff, mm (> 0).
    pub beam_diameter_mm: f64,
    /// Neighbouring lines' footprints must overlap by this fraction, 0 to [`MAX_OVERLAP`].
    pub overlap: f64,
    /// Lines at this surface spacing across the part, interpolated between the measured
    /// sections on the fitted surface, mm (> 0); default one line per measured section.
    pub index_mm: Option<f64>,
    /// The pulser's limit, Hz (> 0): a line whose surface speed / pitch would exceed it is
    /// slowed.
    pub max_prf_hz: Option<f64>,
}

/// `[cscan]`, checked (mm, Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cscan {
    /// Surface distance between pulses, mm.
    pub pitch_mm: f64,
    /// Beam footprint diameter on the surface, mm.
    pub beam_diameter_mm: f64,
    /// Required overlap fraction of neighbouring footprints, in [0, 0.9].
    pub overlap: f64,
    /// Spacing of interpolated lines, mm, if asked.
    pub index_mm: Option<f64>,
    /// Pulse repetition frequency limit, Hz, if any.
    pub max_prf_hz: Option<f64>,
}

impl Cscan {
    /// The largest spacing of neighbouring lines that keeps the overlap:
    /// beam_diameter · (1 − overlap), mm.
    pub fn max_spacing_mm(&self) -> f64 {
        self.beam_diameter_mm * (1.0 - self.overlap)
    }
}

fn positive(errors: &KeyErrors<'_>, key: &str, value: f64) -> Result<f64, ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(errors.at(
            key,
            format!(
                "must be a finite number > 0, got {}",
                crate::profile::number(value)
            ),
        ))
    }
}

impl CscanConfig {
    /// Checks every value.
    ///
    /// ```
    /// use lieplan::config::{CscanConfig, KeyErrors};
    /// use std::path::Path;
    /// let errors = KeyErrors { file: Path::new("scan.toml") };
    /// let c = CscanConfig { pitch_mm: 0.5, beam_diameter_mm: 2.0, overlap: 0.25, index_mm: None, max_prf_hz: None };
    /// assert_eq!(c.checked(&errors).unwrap().max_spacing_mm(), 1.5);
    /// let bad = CscanConfig { overlap: 0.95, ..c };
    /// assert!(bad.checked(&errors).unwrap_err().to_string().contains("cscan.overlap"));
    /// ```
    ///
    /// # Errors
    /// [`ConfigError::Value`] naming the key: a pitch, beam, index or pulse rate not finite and
    /// positive, an overlap outside [0, 0.9].
    pub fn checked(&self, errors: &KeyErrors<'_>) -> Result<Cscan, ConfigError> {
        let pitch_mm = positive(errors, "cscan.pitch_mm", self.pitch_mm)?;
        let beam_diameter_mm = positive(errors, "cscan.beam_diameter_mm", self.beam_diameter_mm)?;
        if !(self.overlap.is_finite() && (0.0..=MAX_OVERLAP).contains(&self.overlap)) {
            return Err(errors.at(
                "cscan.overlap",
                format!(
                    "must be a fraction from 0 to {MAX_OVERLAP}, got {}",
                    crate::profile::number(self.overlap)
                ),
            ));
        }
        let index_mm = self
            .index_mm
            .map(|v| positive(errors, "cscan.index_mm", v))
            .transpose()?;
        let max_prf_hz = self
            .max_prf_hz
            .map(|v| positive(errors, "cscan.max_prf_hz", v))
            .transpose()?;
        Ok(Cscan {
            pitch_mm,
            beam_diameter_mm,
            overlap: self.overlap,
            index_mm,
            max_prf_hz,
        })
    }
}
