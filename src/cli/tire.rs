//! `pushrod tire curve|invert`: Magic Formula force curves and slip-angle inversion from a
//! `.tir` file, on the command line.
//!
//! Values are taken as text and validated here (raw → validated), so every bad argument
//! becomes one line naming the flag: `pushrod: <command line>: --alpha-deg: …`, exit code 2.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::tire::{TireProperties, invert_lateral_force, read_tir};

/// Largest number of grid values one flag may expand to (an accidental `0:1e9:1` is an error).
const MAX_GRID_VALUES: usize = 100_000;

/// Physical ranges of the arguments (a passenger-car tire; far beyond any real operating
/// point, so only nonsense is refused): normal load \[N\], lateral force \[N\], slip and
/// inclination angles \[deg\].
const FZ_RANGE_N: (f64, f64) = (0.0, 1e5);
const FY_RANGE_N: (f64, f64) = (-1e5, 1e5);
const ALPHA_RANGE_DEG: (f64, f64) = (-90.0, 90.0);
const CAMBER_RANGE_DEG: (f64, f64) = (-30.0, 30.0);

/// `value` when it lies in `[lo, hi]`, else an error naming the flag.
fn in_range(flag: &str, value: f64, (lo, hi): (f64, f64)) -> Result<f64> {
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(flag_error(
            flag,
            format!("expected a value in [{lo}, {hi}], found {value}"),
        ))
    }
}

/// Arguments of `pushrod tire`.
#[derive(Debug, Args)]
pub struct TireArgs {
    #[command(subcommand)]
    command: TireCommand,
}

#[derive(Debug, Subcommand)]
enum TireCommand {
    /// Print the lateral force Fy over loads, slip angles and cambers as CSV
    /// (columns fz_n,alpha_rad,alpha_deg,camber_rad,fy_n; ISO slip and sign, as in the file).
    Curve {
        /// The .tir property file.
        file: PathBuf,
        /// Normal loads in N: a comma list (2000,4000) or start:stop:step.
        #[arg(long, allow_hyphen_values = true)]
        fz: String,
        /// ISO slip angles in degrees: a comma list or start:stop:step (e.g. -12:12:0.5).
        #[arg(long = "alpha-deg", allow_hyphen_values = true)]
        alpha_deg: String,
        /// Inclination (camber) angles in degrees: a comma list or start:stop:step.
        #[arg(long = "camber-deg", default_value = "0", allow_hyphen_values = true)]
        camber_deg: String,
    },
    /// Print the ISO slip angle that gives a lateral force, the residual and the saturation
    /// flag.
    Invert {
        /// The .tir property file.
        file: PathBuf,
        /// Normal load in N.
        #[arg(long, allow_hyphen_values = true)]
        fz: String,
        /// Target lateral force in N, ISO sign.
        #[arg(long, allow_hyphen_values = true)]
        fy: String,
        /// Inclination (camber) angle in degrees.
        #[arg(long = "camber-deg", default_value = "0", allow_hyphen_values = true)]
        camber_deg: String,
        /// Print JSON: {"alpha_rad", "alpha_deg", "residual_n", "saturated"}.
        #[arg(long)]
        json: bool,
    },
}

/// The `--json` output of `pushrod tire invert`, in this key order.
#[derive(Debug, Serialize)]
struct InvertReport {
    alpha_rad: f64,
    alpha_deg: f64,
    residual_n: f64,
    saturated: bool,
}

fn flag_error(flag: &str, message: String) -> Error {
    Error::input("<command line>", flag, message)
}

/// One finite number given to `flag`.
fn parse_number(flag: &str, text: &str) -> Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(flag_error(
            flag,
            format!("expected a finite number, found `{text}`"),
        )),
    }
}

/// A comma list (`1,2,3`) or an inclusive grid `start:stop:step` (each point start + i·step,
/// never accumulated) given to `flag`.
fn parse_values(flag: &str, text: &str) -> Result<Vec<f64>> {
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(flag_error(
                flag,
                format!("expected start:stop:step, found `{text}`"),
            ));
        }
        let start = parse_number(flag, parts[0])?;
        let stop = parse_number(flag, parts[1])?;
        let step = parse_number(flag, parts[2])?;
        if step <= 0.0 {
            return Err(flag_error(
                flag,
                format!("the step of start:stop:step must be positive, found {step} in `{text}`"),
            ));
        }
        if stop < start {
            return Err(flag_error(
                flag,
                format!("stop {stop} is below start {start} in `{text}`"),
            ));
        }
        // The small allowance keeps `stop` when (stop − start)/step is an integer up to rounding.
        let intervals = ((stop - start) / step * (1.0 + 1e-12)).floor();
        if intervals >= MAX_GRID_VALUES as f64 {
            return Err(flag_error(
                flag,
                format!("`{text}` gives more than {MAX_GRID_VALUES} values"),
            ));
        }
        return Ok((0..=intervals as usize)
            .map(|i| start + i as f64 * step)
            .collect());
    }
    text.split(',')
        .map(|item| parse_number(flag, item))
        .collect()
}

/// Read a `.tir` file and print its warnings (once each) on standard error.
fn read_tire(file: &std::path::Path) -> Result<TireProperties> {
    let tire = read_tir(file)?;
    for warning in &tire.warnings {
        eprintln!("pushrod: warning: {warning}");
    }
    Ok(tire)
}

/// Run `pushrod tire …`.
pub fn run(args: TireArgs) -> Result<ExitCode> {
    match args.command {
        TireCommand::Curve {
            file,
            fz,
            alpha_deg,
            camber_deg,
        } => {
            let loads = parse_values("--fz", &fz)?;
            let alphas = parse_values("--alpha-deg", &alpha_deg)?;
            let cambers = parse_values("--camber-deg", &camber_deg)?;
            for &x in &loads {
                in_range("--fz", x, FZ_RANGE_N)?;
            }
            for &x in &alphas {
                in_range("--alpha-deg", x, ALPHA_RANGE_DEG)?;
            }
            for &x in &cambers {
                in_range("--camber-deg", x, CAMBER_RANGE_DEG)?;
            }
            let rows = loads.len() * alphas.len() * cambers.len();
            if rows > MAX_GRID_VALUES * 10 {
                return Err(Error::Usage(format!(
                    "--fz × --alpha-deg × --camber-deg give {rows} rows, more than {}",
                    MAX_GRID_VALUES * 10
                )));
            }
            let tire = read_tire(&file)?.magic_formula;
            let mut csv = String::from("fz_n,alpha_rad,alpha_deg,camber_rad,fy_n\n");
            for &fz_n in &loads {
                for &camber in &cambers {
                    let gamma = camber.to_radians();
                    for &alpha in &alphas {
                        let alpha_rad = alpha.to_radians();
                        let fy = tire.lateral_force(fz_n, alpha_rad, gamma);
                        csv.push_str(&format!("{fz_n},{alpha_rad},{alpha},{gamma},{fy}\n"));
                    }
                }
            }
            super::write_stdout(&csv)?;
        }
        TireCommand::Invert {
            file,
            fz,
            fy,
            camber_deg,
            json,
        } => {
            let fz_n = in_range("--fz", parse_number("--fz", &fz)?, FZ_RANGE_N)?;
            let fy_n = in_range("--fy", parse_number("--fy", &fy)?, FY_RANGE_N)?;
            let gamma = in_range(
                "--camber-deg",
                parse_number("--camber-deg", &camber_deg)?,
                CAMBER_RANGE_DEG,
            )?
            .to_radians();
            let tire = read_tire(&file)?.magic_formula;
            let inv = invert_lateral_force(&tire, fz_n, gamma, fy_n);
            let report = InvertReport {
                alpha_rad: inv.alpha_iso_rad,
                alpha_deg: inv.alpha_iso_rad.to_degrees(),
                residual_n: inv.residual_n,
                saturated: inv.saturated,
            };
            let text = if json {
                let mut s = serde_json::to_string(&report)
                    .map_err(|e| Error::Internal(format!("cannot write JSON: {e}")))?;
                s.push('\n');
                s
            } else {
                format!(
                    "alpha_rad = {}\nalpha_deg = {}\nresidual_n = {}\nsaturated = {}\n\
                     shortfall_n = {}\n",
                    report.alpha_rad,
                    report.alpha_deg,
                    report.residual_n,
                    report.saturated,
                    inv.shortfall_n
                )
            };
            super::write_stdout(&text)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_inclusive_and_not_accumulated() {
        let v = parse_values("--x", "-12:12:0.5").unwrap();
        assert_eq!(v.len(), 49);
        assert_eq!(v[0], -12.0);
        assert_eq!(v[48], 12.0);
        let v = parse_values("--x", "0:0.3:0.1").unwrap();
        assert_eq!(v.len(), 4);
        assert_eq!(v[3], 3.0 * 0.1);
    }

    #[test]
    fn lists_and_bad_values() {
        assert_eq!(
            parse_values("--fz", "2000,4000").unwrap(),
            vec![2000.0, 4000.0]
        );
        for bad in [
            "1:2",
            "1:2:0",
            "1:2:-1",
            "2:1:1",
            "a,b",
            "nan",
            "1,,2",
            "0:1e9:1e-3",
        ] {
            let message = parse_values("--fz", bad).unwrap_err().to_string();
            assert!(message.starts_with("<command line>: --fz: "), "{message}");
        }
    }
}
