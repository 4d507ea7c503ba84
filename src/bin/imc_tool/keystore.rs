//! `imc_tool keystore`: see [`imc_ros2::ros::security::keystore`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use imc_ros2::ros::security::keystore::{self, EnclaveRole};

/// `imc_tool keystore` arguments.
#[derive(Debug, Args)]
pub struct KeystoreArgs {
    #[command(subcommand)]
    command: KeystoreCommand,
}

#[derive(Debug, Subcommand)]
enum KeystoreCommand {
    /// A new keystore at DIR (must not exist or be empty): CA and governance.
    Create {
        /// Keystore directory.
        dir: PathBuf,
    },
    /// A new enclave (e.g. /imc_ros2/bridge) in the keystore DIR.
    Enclave {
        /// Keystore directory.
        dir: PathBuf,
        /// Enclave path: /name[/name...], letters, digits, '_'.
        enclave: String,
        /// coordinator | operator | bridge | viewer.
        #[arg(long)]
        role: EnclaveRole,
        /// Validity of the permissions, years from today.
        #[arg(long, default_value_t = 10)]
        years: u32,
    },
}

/// `YYYY-MM-DDT00:00:00` of a day count since 1970-01-01 (proleptic Gregorian).
fn iso_date(days: i64) -> String {
    let (y, m, d) = imc_ros2::clock::civil_from_days(days);
    format!("{y:04}-{m:02}-{d:02}T00:00:00")
}

pub fn run(args: &KeystoreArgs) -> anyhow::Result<ExitCode> {
    match &args.command {
        KeystoreCommand::Create { dir } => {
            keystore::create(dir)?;
            println!("keystore created: {}", dir.display());
        }
        KeystoreCommand::Enclave {
            dir,
            enclave,
            role,
            years,
        } => {
            let today = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| (d.as_secs() / 86_400) as i64)
                .unwrap_or(0);
            let until = today + i64::from(*years).min(100) * 365;
            let d =
                keystore::add_enclave(dir, enclave, *role, &iso_date(today - 1), &iso_date(until))?;
            println!("enclave {enclave} ({role:?}): {}", d.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::iso_date;

    #[test]
    fn dates() {
        assert_eq!(iso_date(0), "1970-01-01T00:00:00");
        assert_eq!(iso_date(20_454), "2026-01-01T00:00:00");
        assert_eq!(iso_date(11_016), "2000-02-29T00:00:00");
    }
}
