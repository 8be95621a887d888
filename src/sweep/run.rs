//! Run sweep cases in parallel through the full pipeline (`cli::run::execute`, quiet, no
//! trace) and turn each summary into a table row.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use rayon::prelude::*;

use super::flatten::{cell, is_timing, numeric_leaves};
use super::table::{Row, SweepTable, SPEED_COLUMN};
use super::{SweepCase, SweepSpec};
use crate::cli::run::{execute, RunArgs};
use crate::machine;

/// The metrics and timing of one case.
#[derive(Debug, Clone)]
pub struct CaseOutput {
    pub case: SweepCase,
    /// Case-determined numeric metrics (dotted columns).
    pub metrics: Vec<(String, f64)>,
    /// Wall-clock columns (see [`super::flatten::is_timing`]).
    pub timing: Vec<(String, f64)>,
}

/// `stepflex run` arguments for one case.
pub fn run_args(spec: &SweepSpec, case: &SweepCase) -> RunArgs {
    RunArgs {
        file: case.file.clone(),
        machine: spec.machine.clone(),
        set: case.set_args(),
        out: None,
        pace: None,
        ideal: spec.ideal,
        rigid_structure: false,
        dt: None,
        trace_hz: 200.0,
        speed: case.speed_mm_s,
        strict: false,
        json: false,
        quiet: true,
    }
}

/// Run one case.
pub fn run_case(spec: &SweepSpec, case: &SweepCase) -> anyhow::Result<CaseOutput> {
    let args = run_args(spec, case);
    let what = || {
        format!(
            "sweep case {} ({}{}{})",
            case.index,
            case.file.display(),
            case.overrides
                .iter()
                .map(|(k, v)| format!(", {k}={v}"))
                .collect::<String>(),
            case.speed_mm_s
                .map_or(String::new(), |s| format!(", {s} mm/s"))
        )
    };
    let profile = machine::load(&args.machine, &args.set).with_context(what)?;
    let result = execute(&args, &profile, None).with_context(what)?;
    let json = serde_json::to_value(&result.summary).with_context(what)?;
    let (timing, metrics) = numeric_leaves(&json)
        .into_iter()
        .partition(|(k, _)| is_timing(k));
    Ok(CaseOutput {
        case: case.clone(),
        metrics,
        timing,
    })
}

/// Run `cases` on the current rayon pool; outputs in case order.
pub fn run_cases(spec: &SweepSpec, cases: &[SweepCase]) -> anyhow::Result<Vec<CaseOutput>> {
    cases
        .par_iter()
        .with_max_len(1)
        .map(|c| run_case(spec, c))
        .collect()
}

/// Parameter columns of a sweep: `file`, each `--set` key, `speed_mm_s`.
pub fn param_columns(spec: &SweepSpec) -> Vec<String> {
    let mut v = vec!["file".to_string()];
    v.extend(spec.parameters.iter().map(|p| p.key.clone()));
    v.push(SPEED_COLUMN.to_string());
    v
}

fn param_cells(case: &SweepCase) -> Vec<String> {
    let mut v = vec![display(&case.file)];
    v.extend(case.overrides.iter().map(|(_, val)| val.clone()));
    v.push(case.speed_mm_s.map_or(String::new(), cell));
    v
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

/// The main table (case metrics) and the timing table of a set of outputs.
pub fn tables(spec: &SweepSpec, outputs: &[CaseOutput]) -> (SweepTable, SweepTable) {
    let row = |o: &CaseOutput, cols: &[(String, f64)]| Row {
        case: o.case.index,
        params: param_cells(&o.case),
        metrics: cols
            .iter()
            .map(|(k, v)| (k.clone(), cell(*v)))
            .collect::<BTreeMap<_, _>>(),
    };
    let main = SweepTable::new(
        param_columns(spec),
        outputs.iter().map(|o| row(o, &o.metrics)).collect(),
    );
    let timing = SweepTable::new(
        param_columns(spec),
        outputs.iter().map(|o| row(o, &o.timing)).collect(),
    );
    (main, timing)
}
