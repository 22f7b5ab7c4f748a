//! `soar check FILE…`: validate scenario and airframe files without flying them.

use std::process::ExitCode;

use soar_scenario::CheckedFile;

use crate::args::CheckArgs;

pub(crate) fn command(args: &CheckArgs) -> ExitCode {
    let mut failed = false;
    for file in &args.files {
        match soar_scenario::check_file(file) {
            Ok(CheckedFile::Scenario(name)) => {
                println!("ok  {} (scenario `{name}`)", file.display())
            }
            Ok(CheckedFile::Airframe(name)) => {
                println!("ok  {} (airframe `{name}`)", file.display())
            }
            Err(error) => {
                eprintln!("soar: {error}");
                failed = true;
            }
        }
    }
    if failed {
        ExitCode::from(super::EXIT_CONFIG)
    } else {
        ExitCode::SUCCESS
    }
}
