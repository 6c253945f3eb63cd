//! Reader for `.tir` tyre property files (PAC2002 and MF-Tyre FITTYP 52, 61, 62): the lateral
//! pure-slip coefficients, FNOMIN, VERTICAL_STIFFNESS, UNLOADED_RADIUS and the scaling
//! factors, converted to SI by the file's `[UNITS]`.
//!
//! Syntax: `[SECTION]` headers; `KEY = value` lines; strings in single quotes; `$` and `!`
//! start a comment (also after a value, never inside quotes). Keys and section names are
//! case-insensitive. Unknown sections, unknown keys and lines that are not `KEY = value`
//! (the tables of `[SHAPE]`, for instance) are skipped. A key repeated within a section is an
//! error naming both lines.
//!
//! Units: the MF coefficients are dimensionless (angles in radians); `[UNITS]` converts the
//! dimensional values read here: FNOMIN (FORCE), UNLOADED_RADIUS (LENGTH),
//! VERTICAL_STIFFNESS (FORCE/LENGTH). `ANGLE` must be radians, since the coefficients that
//! multiply γ are per radian.
//!
//! Scope for FITTYP 61/62 (MF 6.1/6.2) files: the lateral force is evaluated with the MF 5.2
//! equations, reading PKY4 (2 in MF 5.2); MF 6.x's extra camber and pressure terms (PKY5–PKY7,
//! PEY5, PPY1–PPY5) are not read, so such a file is exact at γ = 0 and nominal pressure only.
//!
//! Warnings (returned in [`TireProperties::warnings`], printed once by the command layer):
//! MF 6.x camber and pressure terms with non-zero values, and an `INFLPRES` other than
//! `NOMPRES`, which the MF 5.2 equations ignore.
//!
//! Errors (all collected, one line each): a missing required key, a value that is not a
//! finite number, an unknown unit, and non-physical values (FNOMIN ≤ 0, LFZO ≤ 0, Cy ≤ 0,
//! Dy = 0 or Kya = 0 at nominal load, PKY2 = 0, VERTICAL_STIFFNESS or UNLOADED_RADIUS ≤ 0).
//! Each names the file, the line (or the section for a missing key) and the key.

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, InputError, Result};
use crate::tire::magic_formula::{LateralCoefficients, MagicFormula, ScalingCoefficients};

/// What a `.tir` file says about the tyre, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct TireProperties {
    /// The lateral pure-slip Magic Formula (its `fnomin` equals `fnomin_n`).
    pub magic_formula: MagicFormula,
    /// FNOMIN: nominal wheel load \[N\].
    pub fnomin_n: f64,
    /// VERTICAL_STIFFNESS \[N/m\], if the file gives it.
    pub vertical_stiffness_n_per_m: Option<f64>,
    /// UNLOADED_RADIUS \[m\], if the file gives it.
    pub unloaded_radius_m: Option<f64>,
    /// What the file says that the model ignores (MF 6.x camber and pressure terms, an
    /// inflation pressure other than the nominal one), one sentence each naming the file,
    /// for the command layer to print once.
    pub warnings: Vec<String>,
}

/// Read and validate a `.tir` file.
pub fn read_tir(path: &Path) -> Result<TireProperties> {
    let text = crate::json::read_text(path)?;
    parse_tir(&text, &path.display().to_string())
}

/// One `KEY = value` entry.
#[derive(Debug, Clone)]
struct Entry {
    /// The value's text: unquoted for a string, trimmed otherwise.
    text: String,
    quoted: bool,
    /// 1-based line number.
    line: usize,
}

/// The entries of a file by (section, key), both upper case.
struct Document<'a> {
    file: &'a str,
    entries: HashMap<(String, String), Entry>,
}

/// Cut a comment (`$` or `!` outside single quotes) off a line.
fn strip_comment(line: &str) -> &str {
    let mut in_quotes = false;
    for (i, ch) in line.char_indices() {
        match ch {
            '\'' => in_quotes = !in_quotes,
            '$' | '!' if !in_quotes => return &line[..i],
            _ => {}
        }
    }
    line
}

impl<'a> Document<'a> {
    fn parse(text: &str, file: &'a str) -> std::result::Result<Self, Vec<InputError>> {
        let mut entries = HashMap::new();
        let mut errors = Vec::new();
        let mut section = String::new();
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let content = strip_comment(raw).trim();
            if content.is_empty() {
                continue;
            }
            if let Some(rest) = content.strip_prefix('[') {
                match rest.strip_suffix(']') {
                    Some(name) => section = name.trim().to_ascii_uppercase(),
                    None => errors.push(InputError::new(
                        file,
                        format!("line {line}"),
                        format!("expected a section header `[NAME]`, found `{content}`"),
                    )),
                }
                continue;
            }
            let Some((key, value)) = content.split_once('=') else {
                continue; // table rows and other non-`KEY = value` lines are not ours
            };
            let key = key.trim().to_ascii_uppercase();
            let value = value.trim();
            let entry = if let Some(rest) = value.strip_prefix('\'') {
                match rest.split_once('\'') {
                    Some((inner, _)) => Entry {
                        text: inner.to_string(),
                        quoted: true,
                        line,
                    },
                    None => {
                        errors.push(InputError::new(
                            file,
                            format!("line {line}, {key}"),
                            format!("unterminated quoted string {value}"),
                        ));
                        continue;
                    }
                }
            } else {
                Entry {
                    text: value.to_string(),
                    quoted: false,
                    line,
                }
            };
            let earlier = entries
                .get(&(section.clone(), key.clone()))
                .map(|e: &Entry| e.line);
            if let Some(earlier) = earlier {
                errors.push(InputError::new(
                    file,
                    format!("line {line}, {key}"),
                    format!(
                        "expected each key once in [{section}], found {key} also on line {earlier}"
                    ),
                ));
                continue;
            }
            entries.insert((section.clone(), key), entry);
        }
        if errors.is_empty() {
            Ok(Self { file, entries })
        } else {
            Err(errors)
        }
    }

    fn get(&self, section: &str, key: &str) -> Option<&Entry> {
        self.entries.get(&(section.to_string(), key.to_string()))
    }

    fn error_at(&self, entry: &Entry, key: &str, message: impl Into<String>) -> InputError {
        InputError::new(self.file, format!("line {}, {key}", entry.line), message)
    }

    /// A finite number, or None if the key is absent; a bad value is pushed to `errors`.
    fn number(&self, section: &str, key: &str, errors: &mut Vec<InputError>) -> Option<f64> {
        let entry = self.get(section, key)?;
        match entry.text.parse::<f64>() {
            Ok(x) if x.is_finite() && !entry.quoted => Some(x),
            _ => {
                errors.push(self.error_at(
                    entry,
                    key,
                    format!("expected a finite number, found `{}`", entry.text),
                ));
                None
            }
        }
    }

    /// A required finite number; a missing key is pushed to `errors` (and NaN returned).
    fn required(&self, section: &str, key: &str, errors: &mut Vec<InputError>) -> f64 {
        if self.get(section, key).is_none() {
            errors.push(InputError::new(
                self.file,
                format!("[{section}]"),
                format!("missing required key {key}"),
            ));
            return f64::NAN;
        }
        self.number(section, key, errors).unwrap_or(f64::NAN)
    }

    /// An optional number with its default.
    fn optional(
        &self,
        section: &str,
        key: &str,
        default: f64,
        errors: &mut Vec<InputError>,
    ) -> f64 {
        self.number(section, key, errors).unwrap_or(default)
    }

    /// Report a bad value of `section`/`key` at its line.
    fn report(&self, section: &str, key: &str, message: String, errors: &mut Vec<InputError>) {
        if let Some(entry) = self.get(section, key) {
            errors.push(self.error_at(entry, key, message));
        }
    }

    /// The SI factor of the unit named by `[UNITS] key`, or 1 (SI) if the key is absent.
    fn unit(&self, key: &str, table: &[(&[&str], f64)], errors: &mut Vec<InputError>) -> f64 {
        let Some(entry) = self.get("UNITS", key) else {
            return 1.0;
        };
        let name = entry.text.trim().to_ascii_lowercase();
        for (names, factor) in table {
            if names.contains(&name.as_str()) {
                return *factor;
            }
        }
        let known: Vec<&str> = table.iter().map(|(names, _)| names[0]).collect();
        errors.push(self.error_at(
            entry,
            key,
            format!(
                "unknown unit `{}`; expected one of {}",
                entry.text,
                known.join(", ")
            ),
        ));
        1.0
    }

    /// The `[MODEL]` declaration must be PAC2002 or FITTYP 52, 61, 62.
    fn check_model(&self, errors: &mut Vec<InputError>) {
        let format = self.get("MODEL", "PROPERTY_FILE_FORMAT");
        if format.is_some_and(|e| e.text.trim().eq_ignore_ascii_case("PAC2002")) {
            return;
        }
        if let Some(entry) = self.get("MODEL", "FITTYP") {
            if matches!(entry.text.trim(), "52" | "61" | "62") {
                return;
            }
            errors.push(self.error_at(
                entry,
                "FITTYP",
                format!(
                    "unsupported Magic Formula version `{}`: expected 52, 61 or 62 \
                     (or PROPERTY_FILE_FORMAT = 'PAC2002')",
                    entry.text
                ),
            ));
            return;
        }
        match format {
            Some(entry) => errors.push(self.error_at(
                entry,
                "PROPERTY_FILE_FORMAT",
                format!(
                    "unsupported property file format `{}`: expected 'PAC2002' (or FITTYP = \
                     52, 61 or 62)",
                    entry.text
                ),
            )),
            None => errors.push(InputError::new(
                self.file,
                "[MODEL]",
                "missing PROPERTY_FILE_FORMAT = 'PAC2002' or FITTYP = 52, 61 or 62",
            )),
        }
    }
}

const LENGTH_UNITS: &[(&[&str], f64)] = &[
    (&["meter", "meters", "metre", "metres", "m"], 1.0),
    (&["millimeter", "millimeters", "millimetre", "mm"], 1e-3),
    (&["centimeter", "centimeters", "centimetre", "cm"], 1e-2),
    (&["kilometer", "kilometers", "kilometre", "km"], 1e3),
    (&["inch", "inches", "in"], 0.0254),
    (&["foot", "feet", "ft"], 0.3048),
];

const FORCE_UNITS: &[(&[&str], f64)] = &[
    (&["newton", "newtons", "n"], 1.0),
    (&["kilonewton", "kilonewtons", "kn"], 1e3),
    (&["pound_force", "lbf"], 4.448_221_615_260_5),
    (&["kilogram_force", "kgf"], 9.806_65),
    (&["dyne", "dynes"], 1e-5),
];

const ANGLE_UNITS: &[(&[&str], f64)] = &[(&["radian", "radians", "rad"], 1.0)];

/// Required keys of `[LATERAL_COEFFICIENTS]`, in field order of [`LateralCoefficients`].
const LATERAL_REQUIRED: [&str; 17] = [
    "PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PKY1", "PKY2", "PKY3", "PHY1",
    "PHY2", "PVY1", "PVY2", "PVY3", "PVY4",
];

/// Parse and validate `.tir` text; `file` names it in error messages.
///
/// ```
/// let text = std::fs::read_to_string("studies/base/tire_205_60R15.tir").unwrap();
/// let tire = pushrod::tire::parse_tir(&text, "tire_205_60R15.tir").unwrap();
/// assert_eq!(tire.fnomin_n, 4000.0);
/// assert_eq!(tire.magic_formula, pushrod::tire::MagicFormula::pacejka_205_60r15());
/// ```
pub fn parse_tir(text: &str, file: &str) -> Result<TireProperties> {
    let start = text.trim_start_matches('\u{feff}').trim_start();
    if start.starts_with('{') {
        return Err(Error::input(
            file,
            "line 1",
            "expected a .tir property file ([SECTION] headers, KEY = value lines), found a \
             JSON document; a vehicle file names its .tir file at /tire/file",
        ));
    }
    let doc = Document::parse(text, file).map_err(Error::from_list)?;
    let mut errors = Vec::new();
    doc.check_model(&mut errors);

    let length = doc.unit("LENGTH", LENGTH_UNITS, &mut errors);
    let force = doc.unit("FORCE", FORCE_UNITS, &mut errors);
    doc.unit("ANGLE", ANGLE_UNITS, &mut errors);

    let fnomin = doc.required("VERTICAL", "FNOMIN", &mut errors) * force;
    let stiffness = doc
        .number("VERTICAL", "VERTICAL_STIFFNESS", &mut errors)
        .map(|k| k * force / length);
    let radius = doc
        .number("DIMENSION", "UNLOADED_RADIUS", &mut errors)
        .map(|r| r * length);

    let sc = "SCALING_COEFFICIENTS";
    let mut scale = |key: &str| doc.optional(sc, key, 1.0, &mut errors);
    let scaling = ScalingCoefficients {
        lfzo: scale("LFZO"),
        lcy: scale("LCY"),
        lmuy: scale("LMUY"),
        ley: scale("LEY"),
        lky: scale("LKY"),
        lhy: scale("LHY"),
        lvy: scale("LVY"),
        lgay: scale("LGAY"),
    };

    let lc = "LATERAL_COEFFICIENTS";
    let v: Vec<f64> = LATERAL_REQUIRED
        .iter()
        .map(|key| doc.required(lc, key, &mut errors))
        .collect();
    let lateral = LateralCoefficients {
        pcy1: v[0],
        pdy1: v[1],
        pdy2: v[2],
        pdy3: v[3],
        pey1: v[4],
        pey2: v[5],
        pey3: v[6],
        pey4: v[7],
        pky1: v[8],
        pky2: v[9],
        pky3: v[10],
        pky4: doc.optional(lc, "PKY4", 2.0, &mut errors),
        phy1: v[11],
        phy2: v[12],
        phy3: doc.optional(lc, "PHY3", 0.0, &mut errors),
        pvy1: v[13],
        pvy2: v[14],
        pvy3: v[15],
        pvy4: v[16],
    };

    // Non-physical values (NaN from an already-reported problem compares false: no repeat).
    let bad = |x: f64, ok: fn(f64) -> bool| x.is_finite() && !ok(x);
    let positive = |x: f64| x > 0.0;
    let nonzero = |x: f64| x != 0.0;
    let cy = lateral.pcy1 * scaling.lcy;
    let checks = [
        (
            "VERTICAL",
            "FNOMIN",
            bad(fnomin, positive),
            format!("FNOMIN must be a positive load, found {fnomin} N"),
        ),
        (
            "VERTICAL",
            "VERTICAL_STIFFNESS",
            stiffness.is_some_and(|k| bad(k, positive)),
            "VERTICAL_STIFFNESS must be positive".to_string(),
        ),
        (
            "DIMENSION",
            "UNLOADED_RADIUS",
            radius.is_some_and(|r| bad(r, positive)),
            "UNLOADED_RADIUS must be positive".to_string(),
        ),
        (
            sc,
            "LFZO",
            bad(scaling.lfzo, positive),
            "LFZO must be positive".to_string(),
        ),
        (
            lc,
            "PCY1",
            bad(cy, positive),
            format!("the shape factor Cy = PCY1·LCY must be positive, found {cy}"),
        ),
        (
            lc,
            "PDY1",
            bad(lateral.pdy1 * scaling.lmuy, nonzero),
            "the peak factor Dy = PDY1·LMUY·FNOMIN is 0 at nominal load: the tyre has no grip"
                .to_string(),
        ),
        (
            lc,
            "PKY1",
            bad(lateral.pky1 * scaling.lky, nonzero),
            "the cornering stiffness Kya = PKY1·LKY·… is 0: the tyre makes no lateral force"
                .to_string(),
        ),
        (
            lc,
            "PKY2",
            bad(lateral.pky2, nonzero),
            "PKY2 must not be 0 (Kya divides the load by it)".to_string(),
        ),
    ];
    for (section, key, is_bad, message) in checks {
        if is_bad {
            doc.report(section, key, message, &mut errors);
        }
    }

    if !errors.is_empty() {
        return Err(Error::from_list(errors));
    }
    Ok(TireProperties {
        magic_formula: MagicFormula {
            fnomin,
            scaling,
            lateral,
        },
        fnomin_n: fnomin,
        vertical_stiffness_n_per_m: stiffness,
        unloaded_radius_m: radius,
        warnings: doc.ignored(),
    })
}

/// MF 6.x lateral terms the MF 5.2 equations do not have: camber (PKY5–PKY7, PEY5) and
/// inflation pressure (PPY1–PPY5).
const MF6_LATERAL_TERMS: [&str; 9] = [
    "PKY5", "PKY6", "PKY7", "PEY5", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5",
];

impl Document<'_> {
    /// The value of `key` in whichever section holds it.
    fn anywhere(&self, key: &str) -> Option<&Entry> {
        let mut found: Vec<(&(String, String), &Entry)> =
            self.entries.iter().filter(|((_, k), _)| k == key).collect();
        found.sort_by_key(|(_, e)| e.line);
        found.first().map(|(_, e)| *e)
    }

    /// Warnings about what the file gives and the model ignores (see
    /// [`TireProperties::warnings`]). Both pressures are in the file's own unit.
    fn ignored(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        let terms: Vec<&str> = MF6_LATERAL_TERMS
            .iter()
            .copied()
            .filter(|key| {
                self.get("LATERAL_COEFFICIENTS", key)
                    .is_some_and(|e| e.text.parse::<f64>().is_ok_and(|x| x != 0.0))
            })
            .collect();
        if !terms.is_empty() {
            warnings.push(format!(
                "{}: the MF 6.x terms {} are ignored: the lateral force uses the MF 5.2 \
                 equations, exact at zero camber and nominal pressure only",
                self.file,
                terms.join(", ")
            ));
        }
        let number = |key: &str| {
            self.anywhere(key)
                .and_then(|e| e.text.parse::<f64>().ok().map(|x| (x, e.line)))
        };
        if let Some((pressure, line)) = number("INFLPRES") {
            let differs = number("NOMPRES").is_none_or(|(nominal, _)| nominal != pressure);
            if differs {
                warnings.push(format!(
                    "{}: line {line}, INFLPRES: the inflation pressure {pressure} is ignored: \
                     the lateral force is that at the nominal pressure (NOMPRES)",
                    self.file
                ));
            }
        }
        warnings
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comment_inside_quotes_is_kept() {
        assert_eq!(strip_comment("A = 'x$y' $ c"), "A = 'x$y' ");
        assert_eq!(strip_comment("B = 1.0 ! c"), "B = 1.0 ");
        assert_eq!(strip_comment("$ whole line"), "");
    }
}
