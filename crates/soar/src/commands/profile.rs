//! `soar profile FILE`: the scenario's atmosphere and wind over height as CSV.

use std::process::ExitCode;

use soar_research::profile::{parse_altitudes, profile, profile_csv};

use super::{emit, input_error};
use crate::args::ProfileArgs;

pub(crate) fn command(args: &ProfileArgs) -> ExitCode {
    if let Some(out) = &args.table.out
        && let Err(code) = super::check_out_file("--out", out)
    {
        return code;
    }
    let loaded = parse_altitudes(&args.table.altitudes)
        .and_then(|altitudes| Ok((args.scenario.load()?, altitudes)));
    match loaded {
        Ok((loaded, altitudes)) => {
            let rows = profile(&loaded, &altitudes);
            emit(&profile_csv(&rows), args.table.out.as_deref())
        }
        Err(error) => input_error(&error),
    }
}
