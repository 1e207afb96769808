//! `washout design optimal [--json]`: the LQR problems and solutions of the optimal
//! algorithm, and its washout filters.

use super::output::emit;
use nalgebra::DMatrix;
use serde::Serialize;
use std::fmt::Write as _;
use std::process::ExitCode;
use washout::cueing::optimal::{self, ChannelDesign};
use washout::cueing::params::AlgorithmParams;
use washout::cueing::parse_list;
use washout::error::{Error, InputError, Result};

/// Arguments of `design`.
#[derive(clap::Args)]
pub struct DesignArgs {
    /// Algorithm to design: `optimal`, an inline variant, or a parameter file with
    /// `algorithm = "optimal"`.
    algorithm: String,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// A matrix as a list of rows.
fn rows<S: serde::Serializer>(m: &DMatrix<f64>, s: S) -> std::result::Result<S::Ok, S::Error> {
    let rows: Vec<Vec<f64>> = m.row_iter().map(|r| r.iter().copied().collect()).collect();
    rows.serialize(s)
}

fn optional_rows<S: serde::Serializer>(
    m: &Option<&DMatrix<f64>>,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    match m {
        Some(m) => rows(m, s),
        None => s.serialize_none(),
    }
}

/// The washout filter `W(s) = C (sI − A)⁻¹ B + D`.
#[derive(Serialize)]
#[allow(non_snake_case)]
struct FilterJson<'a> {
    #[serde(serialize_with = "rows")]
    A: &'a DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    B: &'a DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    C: &'a DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    D: &'a DMatrix<f64>,
}

/// One channel's LQR problem and solution, as `design --json` prints it.
#[derive(Serialize)]
#[allow(non_snake_case)]
struct ChannelJson<'a> {
    name: &'a str,
    #[serde(serialize_with = "rows")]
    A: &'a DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    B: &'a DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    Q: &'a DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    R: &'a DMatrix<f64>,
    #[serde(serialize_with = "optional_rows")]
    N: Option<&'a DMatrix<f64>>,
    #[serde(serialize_with = "rows")]
    P: &'a DMatrix<f64>,
    #[serde(serialize_with = "rows")]
    K: &'a DMatrix<f64>,
    riccati_relative_residual: f64,
    closed_loop_eigenvalues: Vec<[f64; 2]>,
    filter: FilterJson<'a>,
}

impl<'a> From<&'a ChannelDesign> for ChannelJson<'a> {
    fn from(d: &'a ChannelDesign) -> Self {
        ChannelJson {
            name: d.name,
            A: &d.a,
            B: &d.b,
            Q: &d.q,
            R: &d.r,
            N: d.n.as_ref(),
            P: &d.solution.p,
            K: &d.solution.k,
            riccati_relative_residual: d.solution.relative_residual,
            closed_loop_eigenvalues: d
                .closed_loop_eigenvalues
                .iter()
                .map(|e| [e.0, e.1])
                .collect(),
            filter: FilterJson {
                A: &d.filter_a,
                B: &d.filter_b,
                C: &d.filter_c,
                D: &d.filter_d,
            },
        }
    }
}

#[derive(Serialize)]
struct DesignJson<'a> {
    channels: Vec<ChannelJson<'a>>,
}

fn text(designs: &[ChannelDesign]) -> String {
    let mut out = String::new();
    for d in designs {
        let _ = writeln!(out, "== {} ==", d.name);
        let _ = writeln!(
            out,
            "A' P + P A - (P B + N) R^-1 (B' P + N') + Q = 0, K = R^-1 (B' P + N'), N = 0"
        );
        let _ = writeln!(out, "A ={:.5}B ={:.5}Q ={:.5}R ={:.5}", d.a, d.b, d.q, d.r);
        let _ = writeln!(out, "P ={:.6}K ={:.6}", d.solution.p, d.solution.k);
        let _ = writeln!(
            out,
            "Riccati relative residual: {:.3e}",
            d.solution.relative_residual
        );
        let _ = writeln!(out, "closed-loop eigenvalues:");
        for e in &d.closed_loop_eigenvalues {
            let _ = writeln!(out, "  {:+.6} {:+.6}i", e.0, e.1);
        }
        let _ = writeln!(out, "washout filter W(s) = C (sI - A)^-1 B + D:");
        let _ = writeln!(
            out,
            "A ={:.5}B ={:.5}C ={:.5}D ={:.5}",
            d.filter_a, d.filter_b, d.filter_c, d.filter_d
        );
    }
    out
}

pub fn design(args: DesignArgs) -> Result<ExitCode> {
    // Errors name the argument as given here, not `--cueing` (design has no such flag).
    let specs = parse_list(&args.algorithm).map_err(|mut e| {
        if e.source_name == "--cueing" {
            e.source_name = format!("design {}", args.algorithm);
        }
        e
    })?;
    let params = match specs.first().map(|s| &s.params) {
        Some(AlgorithmParams::Optimal(p)) if specs.len() == 1 => *p,
        _ => {
            return Err(InputError::new(
                "design",
                format!(
                    "`{}` is not an optimal-control algorithm; only `optimal` has a design to print",
                    args.algorithm
                ),
            )
            .into());
        }
    };
    let designs = optimal::design(&params)
        .map_err(|e| InputError::new(format!("design {}", args.algorithm), e.to_string()))?;
    if args.json {
        let json = DesignJson {
            channels: designs.iter().map(ChannelJson::from).collect(),
        };
        let body =
            serde_json::to_string_pretty(&json).map_err(|e| Error::internal(e.to_string()))?;
        emit(&(body + "\n"));
    } else {
        emit(&text(&designs));
    }
    Ok(ExitCode::SUCCESS)
}
