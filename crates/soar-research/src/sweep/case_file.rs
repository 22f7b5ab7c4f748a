//! A sweep's case files, checked, not trusted: `cases/<k>.csv` must hold the sweep's header and
//! one row that carries its own case number, the plan's parameter values for that case and the
//! header's number of cells (issue 32). A resumed sweep runs a bad one again; a merge refuses it.

use std::path::Path;

use super::SweepPlan;

/// What a case file holds.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum CaseFile {
    /// No file.
    Missing,
    /// A finished case: its row.
    Row(String),
    /// A file that is not this case's row of this sweep, and why.
    Bad(String),
}

/// Reads case `k`'s file in `dir` and checks it: the plan's header, one row and the final newline
/// (a file cut short by a crash is not a finished case), and a row that carries its own case
/// number, the plan's parameter values for that case and the header's number of cells. A case
/// file is checked, not trusted: a resumed sweep runs a bad one again, a merge refuses it.
pub(super) fn read_case(dir: &Path, k: usize, plan: &SweepPlan, header: &str) -> CaseFile {
    let path = super::case_file(dir, k);
    match soar_aero::read_regular_text_file(&path) {
        Ok(text) => match check_case_text(&text, k, plan, header) {
            Ok(row) => CaseFile::Row(row.to_owned()),
            Err(why) => CaseFile::Bad(why),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => CaseFile::Missing,
        Err(e) => CaseFile::Bad(format!("cannot read the file: {e}")),
    }
}

/// The row of a case file's `text`, or why it is not case `k`'s row of `plan`.
pub(super) fn check_case_text<'t>(
    text: &'t str,
    k: usize,
    plan: &SweepPlan,
    header: &str,
) -> Result<&'t str, String> {
    let (file_header, row) = text
        .split_once('\n')
        .ok_or("cut short: no row after the header")?;
    if file_header != header {
        return Err(format!(
            "its header is not this sweep's (expected `{header}`, found `{file_header}`)"
        ));
    }
    let row = row
        .strip_suffix('\n')
        .ok_or("cut short: the row has no final newline")?;
    if row.is_empty() || row.contains('\n') {
        return Err("expected the header and exactly one row".to_owned());
    }
    let cells = csv_cells(row).ok_or("the row's quoted `error` cell is not closed")?;
    let expected = header.split(',').count();
    if cells.len() != expected {
        return Err(format!(
            "the row has {} cells, the header {expected}",
            cells.len()
        ));
    }
    if cells[0] != k.to_string() {
        return Err(format!("the row is numbered `{}`, not case {k}", cells[0]));
    }
    for ((param, value), cell) in plan.params.iter().zip(plan.case_values(k)).zip(&cells[1..]) {
        if cell.parse::<f64>().ok().map(f64::to_bits) != Some(value.to_bits()) {
            return Err(format!(
                "the row's `{}` is `{cell}`, but case {k} has {value:?}",
                param.path
            ));
        }
    }
    Ok(row)
}

/// The message of a checked row whose case could not be built, or `None` for a case that ran.
pub(super) fn row_error(plan: &SweepPlan, row: &str) -> Option<String> {
    let cells = csv_cells(row)?;
    (cells.get(1 + plan.params.len()).map(String::as_str) == Some("error"))
        .then(|| cells.last().cloned().unwrap_or_default())
}

/// The cells of one CSV row as the sweep writes it (a quoted cell with doubled quotes, which only
/// the `error` cell is), or `None` for a quote that is not closed.
pub(super) fn csv_cells(row: &str) -> Option<Vec<String>> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut chars = row.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => cell.push(c),
            (false, '"') if cell.is_empty() => quoted = true,
            (false, ',') => cells.push(std::mem::take(&mut cell)),
            (false, c) => cell.push(c),
        }
    }
    if quoted {
        return None;
    }
    cells.push(cell);
    Some(cells)
}
