//! Writing a scan: `scan.csv` (or `.parquet`) from its ticks, `summary.json`, the C-scan's
//! triggers, and the report (the raster, the coverage map, the time plots, the 3D view and
//! the page) drawn from the same pass.

use std::path::{Path, PathBuf};

use crate::io::output::{OutputDir, OutputError};
use crate::io::parquet::TableKind;
use crate::io::sink::Table;
use crate::report::scan_recorder::ScanRecorder;
use crate::report::view3d::ScanView;
use crate::report::{scan_coverage, scan_figure, scan_page, scan_plots};
use crate::scan::{Scan, ScanError};

use super::{WriteError, WriteOptions};

impl Scan {
    /// Writes `scan.csv` (`scan.parquet` when `options.format` says so), `summary.json`, with
    /// `[cscan]` `triggers.csv` (`triggers.parquet`) and, unless `options.report` is false,
    /// `figures/raster.svg` (with `[cscan]` `figures/coverage.svg`), the time plots
    /// (`figures/scan-speeds.svg`, with a track or rotary `figures/scan-axes.svg`, with a
    /// robot `figures/scan-joints.svg`) and `report.html` into the folder `dir`, atomically
    /// (the folder changes only when every file is complete). Returns the paths written.
    ///
    /// # Errors
    /// The folder cannot be used or a file cannot be written ([`WriteError::Output`]; the
    /// folder is then left as it was), the ticks stop ([`WriteError::Scan`]), or a figure cannot
    /// be drawn.
    pub fn write(
        &self,
        dir: impl AsRef<Path>,
        options: &WriteOptions,
    ) -> Result<Vec<PathBuf>, WriteError> {
        super::committed(dir.as_ref(), |out| self.write_into(out, options))
    }

    /// Writes the scan's files into `out` without committing it; returns their names.
    #[doc(hidden)]
    pub fn write_into(
        &self,
        out: &mut OutputDir,
        options: &WriteOptions,
    ) -> Result<Vec<String>, WriteError> {
        let kind = TableKind::Scan {
            joints: self.setup().robot.is_some(),
        };
        let mut table = Table::create(out, "scan", kind, options.format, self.summary().ticks)?;
        let mut ticks = self.ticks();
        let mut written = 0u64;
        // the 3D view's frames, sampled in the same pass (drawn with the `report` feature)
        let mut view = (options.report && cfg!(feature = "report"))
            .then(|| ScanView::new(self.setup(), self.summary().ticks));
        // and the time plots' envelopes
        let mut recorder = options
            .report
            .then(|| ScanRecorder::new(self.setup(), self.summary().ticks));
        for tick in ticks.by_ref() {
            table.scan_tick(&tick)?;
            if let Some(v) = view.as_mut() {
                v.push(&tick);
            }
            if let Some(r) = recorder.as_mut() {
                r.push(&tick);
            }
            written += 1;
        }
        if let Some(e) = ticks.error() {
            return Err(WriteError::Scan(ScanError::Line {
                line: 0,
                section: self.setup().sections[0].id,
                message: format!("the ticks stopped at tick {written} while writing: {e}"),
            }));
        }
        let json = serde_json::to_vec_pretty(self.summary()).map_err(|e| OutputError::Io {
            path: out.dir().join("summary.json"),
            source: e.into(),
        })?;
        table.finish(out, Some(&String::from_utf8_lossy(&json)))?;
        out.write("summary.json", &json)?;
        let mut files = vec![options.format.file_name("scan"), "summary.json".to_string()];
        if let Some(config) = &self.setup().resolved_config {
            files.push(super::write_config(out, config)?);
        }
        if let Some(cs) = &self.summary().cscan {
            let mut table = Table::create(
                out,
                "triggers",
                TableKind::Triggers,
                options.format,
                cs.pulses,
            )?;
            for (written, p) in self.pulses().enumerate() {
                let p = p.map_err(|e| ScanError::Line {
                    line: 0,
                    section: self.setup().sections[0].id,
                    message: format!("the pulses stopped at pulse {written} while writing: {e}"),
                })?;
                table.trigger(&p)?;
            }
            table.finish(out, Some(&String::from_utf8_lossy(&json)))?;
            files.push(options.format.file_name("triggers"));
        }
        if options.report {
            let n = self.summary().per_line.len();
            // every stride-th point of the sections' points in order, as raster_svg would
            // take them from all of them (it then takes every one): no copy of them all
            let measured = crate::report::view3d::every_nth(
                self.setup().sections.iter().map(|s| s.points.as_slice()),
                scan_figure::MAX_FIGURE_POINTS,
            );
            let svg = scan_figure::raster_svg(
                &measured,
                &self.figure_path,
                &self.outside,
                &self
                    .summary()
                    .per_line
                    .iter()
                    .map(|l| l.speed_scale)
                    .collect::<Vec<_>>(),
                &format!(
                    "lieplan scan: {n} lines, {} ticks, {:.1} s, in part coordinates",
                    self.summary().ticks,
                    self.summary().duration_s
                ),
            )
            .map_err(WriteError::ScanFigure)?;
            out.write("figures/raster.svg", svg.as_bytes())?;
            let title = options
                .title
                .clone()
                .unwrap_or_else(|| format!("lieplan scan: {n} lines"));
            let view = view.map(ScanView::finish);
            let plots = match &recorder {
                Some(r) => {
                    scan_plots::scan_plots(r).map_err(|e| WriteError::TimePlot(e.to_string()))?
                }
                None => Vec::new(),
            };
            let page = scan_page::page_with_figures(self.summary(), &title, view.as_ref(), &plots);
            out.write("report.html", page.as_bytes())?;
            files.push("figures/raster.svg".to_string());
            if let Some(svg) = scan_coverage::coverage_svg(self.summary(), scan_coverage::CAPTION)
                .map_err(WriteError::CoverageFigure)?
            {
                out.write("figures/coverage.svg", svg.as_bytes())?;
                files.push("figures/coverage.svg".to_string());
            }
            for f in plots {
                out.write(&f.file, f.svg.as_bytes())?;
                files.push(f.file);
            }
            files.push("report.html".to_string());
        }
        Ok(files)
    }
}
