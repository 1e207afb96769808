//! Choosing algorithms by name or parameter file.
//!
//! Built-in names: `classical`, `classical-3rd`, `deadzone`, `optimal`, `mpc`, and each of
//! them followed by the dead-zone washout block (seed 000 §2, [`super::deadzone`]):
//! `classical+deadzone` (the same as `deadzone`), `classical-3rd+deadzone`,
//! `optimal+deadzone`, `mpc+deadzone`. A parameter file (`--cueing my.toml`) names its base
//! algorithm and overrides any of its parameters:
//!
//! ```toml
//! algorithm = "classical-3rd"   # any built-in name above
//! label = "soft"                # optional; names the output CSV (default: the file stem)
//! [classical]                   # for the classical family; [optimal], [mpc] for those
//! scale = 0.4
//! [classical.x]
//! hp_wb_radps = 0.8
//! [deadzone]                    # the block, for a `+deadzone` algorithm (or `deadzone`)
//! threshold_mps2 = 0.28
//! ```
//!
//! The classical family keeps its block in `[classical.deadzone]` (as before), which a
//! `[deadzone]` table fills; inline, `deadzone.threshold_mps2=0.3` sets the block of any
//! algorithm that has one (`optimal+deadzone:deadzone.threshold_mps2=0.3`).

use super::CueingAlgorithm;
use super::classical::{self, ClassicalParams};
use super::deadzone::{DeadZoneParams, WithDeadZone};
use super::mpc::{Mpc, MpcError, MpcParams};
use super::optimal::{DesignError, Optimal, OptimalParams};
use crate::config::Source;
use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// The built-in algorithms (each a base that parameter files and inline variants modify).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Algorithm {
    /// Classical washout, 2nd-order high-pass.
    #[serde(rename = "classical")]
    Classical,
    /// Classical washout, 3rd-order high-pass.
    #[serde(rename = "classical-3rd")]
    Classical3rd,
    /// Classical washout with a dead zone and a bang-bang return.
    #[serde(rename = "deadzone")]
    DeadZone,
    /// LQR optimal washout with vestibular models.
    #[serde(rename = "optimal")]
    Optimal,
    /// Model-predictive cueing (receding-horizon QP with vestibular models and the rig's
    /// workspace as constraints).
    #[serde(rename = "mpc")]
    Mpc,
    /// `classical` followed by the dead-zone block: the same parameters and motion as
    /// `deadzone`, under the composed name.
    #[serde(rename = "classical+deadzone")]
    ClassicalDeadZone,
    /// `classical-3rd` followed by the dead-zone block.
    #[serde(rename = "classical-3rd+deadzone")]
    Classical3rdDeadZone,
    /// `optimal` followed by the dead-zone block (seed 000 §4's combination).
    #[serde(rename = "optimal+deadzone")]
    OptimalDeadZone,
    /// `mpc` followed by the dead-zone block.
    #[serde(rename = "mpc+deadzone")]
    MpcDeadZone,
}

impl Algorithm {
    /// The built-in algorithms `all` runs, in that order: the four filter algorithms and
    /// `mpc` (the composed `NAME+deadzone` ones are named to run them).
    pub const ALL: [Algorithm; 5] = [
        Algorithm::Classical,
        Algorithm::Classical3rd,
        Algorithm::DeadZone,
        Algorithm::Optimal,
        Algorithm::Mpc,
    ];

    /// Every built-in algorithm: [`Algorithm::ALL`] and [`Algorithm::WITH_DEAD_ZONE`].
    pub const NAMED: [Algorithm; 9] = [
        Algorithm::Classical,
        Algorithm::Classical3rd,
        Algorithm::DeadZone,
        Algorithm::Optimal,
        Algorithm::Mpc,
        Algorithm::ClassicalDeadZone,
        Algorithm::Classical3rdDeadZone,
        Algorithm::OptimalDeadZone,
        Algorithm::MpcDeadZone,
    ];

    /// The algorithms composed with the dead-zone block, `NAME+deadzone`.
    pub const WITH_DEAD_ZONE: [Algorithm; 4] = [
        Algorithm::ClassicalDeadZone,
        Algorithm::Classical3rdDeadZone,
        Algorithm::OptimalDeadZone,
        Algorithm::MpcDeadZone,
    ];

    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Classical => "classical",
            Algorithm::Classical3rd => "classical-3rd",
            Algorithm::DeadZone => "deadzone",
            Algorithm::Optimal => "optimal",
            Algorithm::Mpc => "mpc",
            Algorithm::ClassicalDeadZone => "classical+deadzone",
            Algorithm::Classical3rdDeadZone => "classical-3rd+deadzone",
            Algorithm::OptimalDeadZone => "optimal+deadzone",
            Algorithm::MpcDeadZone => "mpc+deadzone",
        }
    }

    /// The algorithm without the dead-zone block (`deadzone` → `classical`); itself for the
    /// others.
    pub fn without_dead_zone(self) -> Algorithm {
        match self {
            Algorithm::DeadZone | Algorithm::ClassicalDeadZone => Algorithm::Classical,
            Algorithm::Classical3rdDeadZone => Algorithm::Classical3rd,
            Algorithm::OptimalDeadZone => Algorithm::Optimal,
            Algorithm::MpcDeadZone => Algorithm::Mpc,
            other => other,
        }
    }

    /// Whether the algorithm ends in the dead-zone block.
    pub fn has_dead_zone(self) -> bool {
        self.without_dead_zone() != self
    }

    fn names() -> String {
        Algorithm::NAMED.map(Algorithm::name).join(", ")
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Algorithm::NAMED
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| format!("unknown algorithm `{s}` (known: {})", Algorithm::names()))
    }
}

/// Lane labels that would name a file washout writes itself (`run.json`, `metrics.csv`,
/// `report.md`, the `frames/` folder).
pub const RESERVED_LABELS: &[&str] = &["run", "metrics", "report", "frames"];

/// Longest lane label (bytes).
pub const MAX_LABEL_BYTES: usize = 100;

/// The characters besides letters and digits a label may use.
const LABEL_PUNCTUATION: &str = "-_.+";

/// Check a lane label: it names `<label>.csv` and plots, so it must be a plain file name of
/// letters, digits, '-', '_', '.', '+' (as in `optimal+deadzone`), not `.`/`..`, at most 100
/// bytes and not reserved.
pub fn check_label(label: &str) -> Result<(), String> {
    if label.is_empty() || label.len() > MAX_LABEL_BYTES {
        return Err(format!(
            "label `{label}` must be 1…{MAX_LABEL_BYTES} bytes long"
        ));
    }
    if label == "." || label == ".." || label.starts_with('.') {
        return Err(format!("label `{label}` must not start with '.'"));
    }
    if !label
        .chars()
        .all(|ch| ch.is_ascii_alphanumeric() || LABEL_PUNCTUATION.contains(ch))
    {
        return Err(format!(
            "label `{label}` must use only letters, digits, '-', '_', '.', '+' (it names the output files)"
        ));
    }
    if RESERVED_LABELS
        .iter()
        .any(|r| r.eq_ignore_ascii_case(label))
    {
        return Err(format!(
            "label `{label}` would overwrite a file washout writes itself ({})",
            RESERVED_LABELS.join(", ")
        ));
    }
    Ok(())
}

/// Default ω_b of the 3rd-order high-pass, per axis (rad/s). Chosen here (seed 002's values
/// lost their symbols): x 0.5 (the sheet's §7.2 row 2.5/1/0.5: peak displacement 0.0957 m
/// per m/s²), y and z 1.0 (§7.2 row 4/1/1: 0.0346 m per m/s²).
pub const THIRD_ORDER_WB_RADPS: [f64; 3] = [0.5, 1.0, 1.0];

/// Resolved parameters of one algorithm.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AlgorithmParams {
    /// The classical family (`classical`, `classical-3rd`, `deadzone` and their
    /// `+deadzone` forms; the block's parameters in `ClassicalParams::deadzone`).
    Classical(ClassicalParams),
    /// The optimal (LQR) algorithm.
    Optimal(OptimalParams),
    /// The model-predictive algorithm.
    Mpc(MpcParams),
}

/// One algorithm to run: a label (output file name) and its parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlgorithmSpec {
    /// Names the lane's CSV and plots.
    pub label: String,
    /// The base algorithm.
    pub algorithm: Algorithm,
    /// Resolved parameters.
    pub params: AlgorithmParams,
    /// What the user chose, as `--cueing` takes it again: a built-in name, an inline
    /// variant, or a parameter file's absolute path.
    pub choice: String,
    /// The dead-zone block after an algorithm outside the classical family
    /// (`optimal+deadzone`, `mpc+deadzone`), run by [`WithDeadZone`]; `None` otherwise (the
    /// classical family keeps its block in its parameters).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deadzone: Option<DeadZoneParams>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CueingFile {
    algorithm: Algorithm,
    label: Option<String>,
    classical: Option<ClassicalParams>,
    optimal: Option<OptimalParams>,
    mpc: Option<MpcParams>,
    deadzone: Option<DeadZoneParams>,
}

/// Fill what the base algorithm decides: the high-pass order and the dead-zone block.
fn resolve_classical(algorithm: Algorithm, mut p: ClassicalParams) -> ClassicalParams {
    match algorithm.without_dead_zone() {
        Algorithm::Classical3rd => {
            p.hp_order.get_or_insert(3);
        }
        _ => {
            p.hp_order.get_or_insert(2);
        }
    }
    if algorithm.has_dead_zone() {
        p.deadzone.get_or_insert_with(DeadZoneParams::default);
    }
    p
}

/// Check the block's parameters (the ranges of the classical family's `deadzone.*` rows, and
/// the return at most the threshold); `prefix` is the table holding `deadzone`.
fn validate_dead_zone(
    dz: &DeadZoneParams,
    c: &crate::config::Checker,
    prefix: &str,
) -> Result<(), InputError> {
    let rows: Vec<_> = super::param_table::classical()
        .into_iter()
        .filter(|r| r.key.starts_with("deadzone."))
        .collect();
    let holder = ClassicalParams {
        deadzone: Some(*dz),
        ..ClassicalParams::default()
    };
    super::param_table::check_all(&rows, &holder, c, prefix)?;
    dz.check_return(c, prefix)
}

/// Defaults of a built-in algorithm by name.
pub fn built_in(name: &str) -> Option<AlgorithmSpec> {
    name.parse().ok().map(defaults)
}

/// Defaults of a built-in algorithm.
pub fn defaults(algorithm: Algorithm) -> AlgorithmSpec {
    let params = match algorithm.without_dead_zone() {
        Algorithm::Classical3rd => {
            let mut p = ClassicalParams::default();
            p.x.hp_wb_radps = THIRD_ORDER_WB_RADPS[0];
            p.y.hp_wb_radps = THIRD_ORDER_WB_RADPS[1];
            p.z.hp_wb_radps = THIRD_ORDER_WB_RADPS[2];
            AlgorithmParams::Classical(resolve_classical(algorithm, p))
        }
        Algorithm::Optimal => AlgorithmParams::Optimal(OptimalParams::default()),
        Algorithm::Mpc => AlgorithmParams::Mpc(MpcParams::default()),
        _ => AlgorithmParams::Classical(resolve_classical(algorithm, ClassicalParams::default())),
    };
    let deadzone = (algorithm.has_dead_zone() && !matches!(params, AlgorithmParams::Classical(_)))
        .then(DeadZoneParams::default);
    AlgorithmSpec {
        label: algorithm.name().to_string(),
        algorithm,
        params,
        choice: algorithm.name().to_string(),
        deadzone,
    }
}

/// Parse a parameter file.
pub fn from_toml(source: &Source, default_label: &str) -> Result<AlgorithmSpec, InputError> {
    let file: CueingFile = source.parse()?;
    let c = source.checker();
    let label = file
        .label
        .clone()
        .unwrap_or_else(|| default_label.to_string());
    check_label(&label).map_err(|why| c.error("label", why))?;
    let family = file.algorithm.without_dead_zone();
    let classical_family = !matches!(family, Algorithm::Optimal | Algorithm::Mpc);
    if let Some(dz) = &file.deadzone {
        if !file.algorithm.has_dead_zone() && !classical_family {
            return Err(c.error(
                "deadzone",
                format!(
                    "a [deadzone] table does not apply to algorithm `{}` (use `{}+deadzone`)",
                    file.algorithm, file.algorithm
                ),
            ));
        }
        validate_dead_zone(dz, &c, "")?;
    }
    let deadzone = (file.algorithm.has_dead_zone() && !classical_family)
        .then(|| file.deadzone.unwrap_or_default());
    let params = if family == Algorithm::Mpc {
        for (given, table) in [
            (file.classical.is_some(), "classical"),
            (file.optimal.is_some(), "optimal"),
        ] {
            if given {
                return Err(c.error(
                    table,
                    format!("a [{table}] table does not apply to algorithm `mpc`"),
                ));
            }
        }
        let p = file.mpc.unwrap_or_default();
        p.validate(&c, "mpc.")?;
        AlgorithmParams::Mpc(p)
    } else if file.mpc.is_some() {
        return Err(c.error(
            "mpc",
            format!(
                "an [mpc] table does not apply to algorithm `{}`",
                file.algorithm
            ),
        ));
    } else if family == Algorithm::Optimal {
        if file.classical.is_some() {
            return Err(c.error(
                "classical",
                "a [classical] table does not apply to algorithm `optimal`",
            ));
        }
        let p = file.optimal.unwrap_or_default();
        p.validate(&c, "optimal.")?;
        AlgorithmParams::Optimal(p)
    } else {
        if file.optimal.is_some() {
            return Err(c.error(
                "optimal",
                format!(
                    "an [optimal] table does not apply to algorithm `{}`",
                    file.algorithm
                ),
            ));
        }
        let base = match defaults(file.algorithm).params {
            AlgorithmParams::Classical(p) => p,
            AlgorithmParams::Optimal(_) | AlgorithmParams::Mpc(_) => ClassicalParams::default(),
        };
        let mut given = file.classical.unwrap_or(base);
        if let Some(dz) = file.deadzone {
            if file.classical.is_some_and(|p| p.deadzone.is_some()) {
                return Err(c.error(
                    "deadzone",
                    "give the dead-zone block once: [deadzone] or [classical.deadzone]",
                ));
            }
            given.deadzone = Some(dz);
        }
        // Fields the file leaves out take the defaults, which are the same for the family
        // except the high-pass order and the dead-zone block, resolved here.
        let p = resolve_classical(file.algorithm, given);
        p.validate(&c, "classical.")?;
        AlgorithmParams::Classical(p)
    };
    Ok(AlgorithmSpec {
        label,
        algorithm: file.algorithm,
        params,
        choice: source.name.clone(),
        deadzone,
    })
}

/// Short names accepted in inline variants for the unit-carrying field names.
const ALIASES: &[(&str, &str)] = &[
    ("hp_wn", "hp_wn_radps"),
    ("hp_wb", "hp_wb_radps"),
    ("lp_wn", "lp_wn_radps"),
    ("tilt_rate_limit", "tilt_rate_limit_radps"),
];

/// `NAME:key=value[:key=value…]`, e.g. `classical:x.hp_wn=4.0` or `classical:scale=0.7`:
/// the base algorithm with those parameters changed (keys as in a parameter file's table).
/// An inline variant's value as TOML: an integer as written, any other number as Rust
/// reads it (so `.5` and `5.` work), `true`/`false`, or a quoted string; anything else is
/// an error naming the key (the TOML parser's own words, "invalid mantissa", named nothing).
fn inline_value(item: &str, key: &str, value: &str) -> Result<String, InputError> {
    if value.parse::<i64>().is_ok()
        || value == "true"
        || value == "false"
        || (value.len() >= 2 && value.starts_with('"') && value.ends_with('"'))
    {
        return Ok(value.to_string());
    }
    match value.parse::<f64>() {
        Ok(v) if v.is_nan() => Ok("nan".into()),
        Ok(v) if v.is_infinite() => Ok(if v > 0.0 { "inf" } else { "-inf" }.into()),
        Ok(v) => Ok(format!("{v:?}")),
        Err(_) => Err(InputError::new(
            "--cueing",
            format!("`{key}={value}` in `{item}`: `{value}` is not a number (nor true/false)"),
        )),
    }
}

fn inline_variant(
    item: &str,
    base: Algorithm,
    overrides: &str,
) -> Result<AlgorithmSpec, InputError> {
    let table = match base.without_dead_zone() {
        Algorithm::Optimal => "optimal",
        Algorithm::Mpc => "mpc",
        _ => "classical",
    };
    let mut body = String::new();
    // `deadzone.KEY` sets the dead-zone block, whatever algorithm carries it.
    let mut block = String::new();
    for pair in overrides.split(':') {
        let Some((key, value)) = pair.split_once('=') else {
            return Err(InputError::new(
                "--cueing",
                format!("`{pair}` in `{item}` is not key=value"),
            ));
        };
        let mut key = key.trim().to_string();
        for (short, long) in ALIASES {
            if key == *short || key.ends_with(&format!(".{short}")) {
                key = format!("{}{long}", &key[..key.len() - short.len()]);
            }
        }
        if key.is_empty()
            || !key
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
        {
            return Err(InputError::new(
                "--cueing",
                format!("`{key}` in `{item}` is not a parameter name"),
            ));
        }
        let value = inline_value(item, &key, value.trim())?;
        match key.strip_prefix("deadzone.") {
            Some(rest) => block += &format!("{rest} = {value}\n"),
            None => body += &format!("{key} = {value}\n"),
        }
    }
    let label = label_of(item);
    let mut text = format!("algorithm = \"{base}\"\nlabel = \"{label}\"\n[{table}]\n{body}");
    if !block.is_empty() {
        text += &format!("[deadzone]\n{block}");
    }
    let mut spec =
        from_toml(&Source::new(format!("--cueing {item}"), &text), &label).map_err(|mut e| {
            e.line = None;
            e
        })?;
    spec.choice = item.to_string();
    Ok(spec)
}

/// A lane label made from `text` (an inline variant, or a file's stem): the characters a
/// label may not hold as `_`, leading dots dropped, and a text too long for a file name cut
/// to its first 83 bytes and a hash of the whole (two long texts never share a label).
fn label_of(text: &str) -> String {
    let label: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || LABEL_PUNCTUATION.contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let label = label.trim_start_matches('.');
    if label.len() > MAX_LABEL_BYTES {
        let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        format!("{}-{hash:016x}", &label[..83])
    } else if label.is_empty() {
        "custom".to_string()
    } else {
        label.to_string()
    }
}

/// Parse a comma-separated list of names, files and inline variants, or `all`.
pub fn parse_list(list: &str) -> Result<Vec<AlgorithmSpec>, InputError> {
    let mut out: Vec<AlgorithmSpec> = Vec::new();
    for item in list.split(',').map(str::trim) {
        if item.is_empty() {
            return Err(InputError::new(
                "--cueing",
                format!("empty entry in list `{list}`"),
            ));
        }
        if item == "all" {
            out.extend(Algorithm::ALL.map(defaults));
            continue;
        }
        if let Some(spec) = built_in(item) {
            out.push(spec);
            continue;
        }
        // A file that exists is read as a file even where its name looks like an inline
        // variant (`classical:soft.toml`).
        if let Some((base, overrides)) = item.split_once(':')
            && let Ok(base) = base.parse::<Algorithm>()
            && !std::path::Path::new(item).is_file()
        {
            out.push(inline_variant(item, base, overrides)?);
            continue;
        }
        let text = crate::config::read_text_at_most(item, crate::config::MAX_DATA_FILE_BYTES)
            .map_err(|e| {
                InputError::new(
                    "--cueing",
                    format!(
                        "`{item}` is neither a built-in algorithm ({}) nor a readable file: {e}",
                        Algorithm::names()
                    ),
                )
            })?;
        let path = std::fs::canonicalize(item)
            .map(|p| p.display().to_string())
            .unwrap_or_else(|_| item.to_string());
        // The file's stem is the default label ([`label_of`]); where the file sets none and
        // the stem's label is still refused (a reserved name), the message says where it
        // came from.
        let stem = label_of(
            &std::path::Path::new(item)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
        // Not for a file that is not TOML: its syntax error comes first, below.
        let sets_no_label = text
            .parse::<toml::Table>()
            .is_ok_and(|t| !t.contains_key("label"));
        if sets_no_label && let Err(why) = check_label(&stem) {
            return Err(InputError::new(
                item,
                format!(
                    "the file sets no `label`, so its name gives the lane label, and {why}; \
                     set `label = \"…\"` in the file"
                ),
            ));
        }
        let mut spec = from_toml(&Source::new(item, &text), &stem)?;
        spec.choice = path;
        out.push(spec);
    }
    for (i, a) in out.iter().enumerate() {
        // Case-insensitive: on macOS and Windows `Classical.csv` is `classical.csv`.
        if out[..i]
            .iter()
            .any(|b| b.label.eq_ignore_ascii_case(&a.label))
        {
            return Err(InputError::new(
                "--cueing",
                format!("algorithm label `{}` appears twice", a.label),
            ));
        }
    }
    Ok(out)
}

/// Why an algorithm could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The optimal algorithm's design failed.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The MPC's parameters or the rig do not allow it.
    #[error(transparent)]
    Mpc(#[from] MpcError),
    /// The built-in rig did not load (cannot happen for the embedded file).
    #[error("built-in rig: {0}")]
    Rig(String),
}

impl AlgorithmSpec {
    /// Build the algorithm for step `dt_s`; `mpc` plans in the workspace of the built-in
    /// `default` rig (use [`AlgorithmSpec::build_for_rig`] for another rig).
    pub fn build(&self, dt_s: f64) -> Result<Box<dyn CueingAlgorithm>, BuildError> {
        let inner: Box<dyn CueingAlgorithm> = match &self.params {
            AlgorithmParams::Classical(p) => classical::build(*p, dt_s),
            AlgorithmParams::Optimal(p) => Box::new(Optimal::new(*p, dt_s)?),
            AlgorithmParams::Mpc(_) => {
                let rig = crate::platform::Rig::load("default")
                    .map_err(|e| BuildError::Rig(e.to_string()))?;
                return self.build_for_rig(&rig, dt_s);
            }
        };
        Ok(self.with_dead_zone(inner, dt_s))
    }

    /// `inner` followed by the dead-zone block when [`AlgorithmSpec::deadzone`] asks for it.
    fn with_dead_zone(
        &self,
        inner: Box<dyn CueingAlgorithm>,
        dt_s: f64,
    ) -> Box<dyn CueingAlgorithm> {
        match self.deadzone {
            Some(dz) => Box::new(WithDeadZone::new(inner, dz, dt_s)),
            None => inner,
        }
    }

    /// Build the algorithm for step `dt_s` on `rig` (only `mpc` reads the rig: its
    /// workspace box and leg speed).
    pub fn build_for_rig(
        &self,
        rig: &crate::platform::Rig,
        dt_s: f64,
    ) -> Result<Box<dyn CueingAlgorithm>, BuildError> {
        let inner: Box<dyn CueingAlgorithm> = match &self.params {
            AlgorithmParams::Classical(p) => classical::build(*p, dt_s),
            AlgorithmParams::Optimal(p) => Box::new(Optimal::new(*p, dt_s)?),
            AlgorithmParams::Mpc(p) => Box::new(Mpc::new(*p, rig, dt_s)?),
        };
        Ok(self.with_dead_zone(inner, dt_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_names_resolve() {
        let all = parse_list("all").unwrap();
        assert_eq!(
            all.iter().map(|s| s.label.as_str()).collect::<Vec<_>>(),
            Algorithm::ALL.map(Algorithm::name)
        );
        match &built_in("classical-3rd").unwrap().params {
            AlgorithmParams::Classical(p) => assert_eq!(p.hp_order, Some(3)),
            _ => panic!(),
        }
        match &built_in("deadzone").unwrap().params {
            AlgorithmParams::Classical(p) => assert!(p.deadzone.is_some()),
            _ => panic!(),
        }
    }

    #[test]
    fn inline_variants() {
        let specs =
            parse_list("classical:x.hp_wn=4.0,classical:scale=0.7:y.lp_wn_radps=6").unwrap();
        assert_eq!(specs.len(), 2);
        match (&specs[0].params, &specs[1].params) {
            (AlgorithmParams::Classical(a), AlgorithmParams::Classical(b)) => {
                assert_eq!(a.x.hp_wn_radps, 4.0);
                assert_eq!(b.scale, 0.7);
                assert_eq!(b.y.lp_wn_radps, 6.0);
            }
            _ => panic!(),
        }
        assert_ne!(specs[0].label, specs[1].label);
        let err = parse_list("classical:x.bogus=1").unwrap_err();
        assert!(err.to_string().contains("bogus"), "{err}");
        assert!(parse_list("classical:scale=nan").is_err());
        // Numbers as Rust reads them; a word is named as not a number.
        assert!(parse_list("classical:scale=.5").is_ok());
        let err = parse_list("classical:scale=abc").unwrap_err().to_string();
        assert!(err.contains("`abc` is not a number"), "{err}");
        assert!(parse_list("classical:scale").is_err());
        // A long variant gets a label that fits a file name, unique per variant.
        let long = "classical:x.hp_wn=1:y.hp_wn=1:z.hp_wn=1:x.hp_zeta=1:y.hp_zeta=1:z.hp_zeta=1:x.lp_wn=1:y.lp_wn=1";
        let a = parse_list(long).unwrap();
        let b = parse_list(&long.replace("y.lp_wn=1", "y.lp_wn=2")).unwrap();
        assert!(a[0].label.len() <= 100);
        assert_ne!(a[0].label, b[0].label);
    }

    #[test]
    fn labels_from_names_are_file_names() {
        assert_eq!(label_of("classical:soft"), "classical_soft");
        assert_eq!(label_of(".hidden"), "hidden");
        assert_eq!(label_of(""), "custom");
        assert_eq!(label_of("höhe"), "h_he");
        let long = "x".repeat(150);
        assert!(label_of(&long).len() <= MAX_LABEL_BYTES);
        assert_ne!(label_of(&long), label_of(&"x".repeat(151)));
        for t in ["classical:soft", ".hidden", "", "höhe", &long] {
            assert!(check_label(&label_of(t)).is_ok(), "{t}");
        }
        // A reserved stem is named as coming from the file's name.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.toml");
        std::fs::write(&path, "algorithm = \"classical\"\n").unwrap();
        let e = parse_list(path.to_str().unwrap()).unwrap_err().to_string();
        assert!(
            e.contains("sets no `label`") && e.contains("metrics"),
            "{e}"
        );
        std::fs::write(&path, "algorithm = \"classical\"\nlabel = \"m\"\n").unwrap();
        assert_eq!(parse_list(path.to_str().unwrap()).unwrap()[0].label, "m");
    }

    #[test]
    fn file_overrides_and_errors() {
        let ok = "algorithm = \"classical\"\n[classical]\nscale = 0.3\n[classical.x]\nhp_wn_radps = 3.0\n";
        let spec = from_toml(&Source::new("p.toml", ok), "p").unwrap();
        match spec.params {
            AlgorithmParams::Classical(p) => {
                assert_eq!(p.scale, 0.3);
                assert_eq!(p.x.hp_wn_radps, 3.0);
                assert_eq!(p.y.hp_wn_radps, 4.0);
            }
            _ => panic!(),
        }
        let bad = "algorithm = \"classical\"\n[classical]\nscale = nan\n";
        let err = from_toml(&Source::new("p.toml", bad), "p").unwrap_err();
        assert_eq!(err.line, Some(3));
        assert_eq!(err.field.as_deref(), Some("classical.scale"));
        let bad = "algorithm = \"classical\"\n[classical.x]\nhp_wn_radps = -1.0\n";
        let err = from_toml(&Source::new("p.toml", bad), "p").unwrap_err();
        assert_eq!(err.line, Some(3));
        assert!(from_toml(&Source::new("p.toml", "algorithm = \"fancy\"\n"), "p").is_err());
    }

    #[test]
    fn dead_zone_compositions_resolve() {
        let specs =
            parse_list("classical+deadzone,classical-3rd+deadzone,optimal+deadzone,mpc+deadzone")
                .unwrap();
        assert_eq!(
            specs.iter().map(|s| s.label.as_str()).collect::<Vec<_>>(),
            Algorithm::WITH_DEAD_ZONE.map(Algorithm::name)
        );
        // `classical+deadzone` is `deadzone` under its composed name.
        let old = built_in("deadzone").unwrap();
        assert_eq!(specs[0].params, old.params);
        assert_eq!((specs[0].deadzone, old.deadzone), (None, None));
        match &specs[1].params {
            AlgorithmParams::Classical(p) => {
                assert_eq!(p.hp_order, Some(3));
                assert_eq!(p.deadzone, Some(DeadZoneParams::default()));
                assert_eq!(p.x.hp_wb_radps, THIRD_ORDER_WB_RADPS[0]);
            }
            _ => panic!(),
        }
        assert_eq!(
            specs[2].params,
            AlgorithmParams::Optimal(OptimalParams::default())
        );
        assert_eq!(specs[3].params, AlgorithmParams::Mpc(MpcParams::default()));
        for s in &specs[2..] {
            assert_eq!(s.deadzone, Some(DeadZoneParams::default()));
            assert!(s.algorithm.has_dead_zone());
        }
        assert_eq!(
            Algorithm::OptimalDeadZone.without_dead_zone(),
            Algorithm::Optimal
        );
        assert!(!Algorithm::Optimal.has_dead_zone());
    }

    #[test]
    fn dead_zone_parameters_as_for_deadzone() {
        // Inline: `deadzone.KEY` sets the block of any algorithm that has one.
        let specs = parse_list(
            "optimal+deadzone:deadzone.threshold_mps2=0.35:sway.q_rate=20,deadzone:deadzone.return_accel_mps2=0.2",
        )
        .unwrap();
        assert_eq!(specs[0].deadzone.unwrap().threshold_mps2, 0.35);
        assert_eq!(specs[0].deadzone.unwrap().return_accel_mps2, 0.25);
        match (&specs[0].params, &specs[1].params) {
            (AlgorithmParams::Optimal(o), AlgorithmParams::Classical(c)) => {
                assert_eq!(o.sway.q_rate, 20.0);
                assert_eq!(c.deadzone.unwrap().return_accel_mps2, 0.2);
            }
            _ => panic!(),
        }
        assert!(specs[0].label.starts_with("optimal+deadzone"));
        // A file: a [deadzone] table, for the classical family the same as [classical.deadzone].
        let text = "algorithm = \"mpc+deadzone\"\n[deadzone]\nthreshold_mps2 = 0.4\n";
        let spec = from_toml(&Source::new("m.toml", text), "m").unwrap();
        assert_eq!(spec.deadzone.unwrap().threshold_mps2, 0.4);
        let text = "algorithm = \"classical-3rd+deadzone\"\n[deadzone]\nthreshold_mps2 = 0.4\n";
        match from_toml(&Source::new("c.toml", text), "c").unwrap().params {
            AlgorithmParams::Classical(p) => {
                assert_eq!(p.deadzone.unwrap().threshold_mps2, 0.4);
                assert_eq!(p.hp_order, Some(3));
            }
            _ => panic!(),
        }
        // Errors: the block on an algorithm without one, out of range, return above the
        // threshold (with its line), given twice.
        let err = parse_list("optimal:deadzone.threshold_mps2=0.3").unwrap_err();
        assert!(err.to_string().contains("optimal+deadzone"), "{err}");
        assert!(parse_list("mpc+deadzone:deadzone.threshold_mps2=-1").is_err());
        let bad = "algorithm = \"optimal+deadzone\"\n[deadzone]\nthreshold_mps2 = 0.2\nreturn_accel_mps2 = 0.3\n";
        let err = from_toml(&Source::new("o.toml", bad), "o").unwrap_err();
        assert_eq!(err.field.as_deref(), Some("deadzone.return_accel_mps2"));
        assert_eq!(err.line, Some(4));
        let twice = "algorithm = \"deadzone\"\n[classical.deadzone]\nthreshold_mps2 = 0.3\n[deadzone]\nthreshold_mps2 = 0.3\n";
        assert!(from_toml(&Source::new("t.toml", twice), "t").is_err());
        assert!(check_label("optimal+deadzone").is_ok());
    }
}
