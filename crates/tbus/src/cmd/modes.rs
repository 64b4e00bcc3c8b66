//! `tbus modes`: natural frequencies and damping ratios of both models.

use crate::cli::{Common, ModesArgs};
use crate::error::{CliError, Result};
use crate::models;
use study::ModeRow;

/// The modes of both models; the nonlinear column is `Err` with its reason when the
/// multibody model cannot provide them.
pub fn both(c: &Common) -> Result<(Vec<ModeRow>, Vec<ModeRow>)> {
    let data = models::vehicle(c)?;
    let params = models::derive_params(&data)?;
    let lin = models::linear_modes(&models::linear_model(&params)?);
    let non = models::nonlinear_modes(&data)?;
    Ok((lin, non))
}

/// A text table of two mode lists side by side.
pub fn table(lin: &[ModeRow], non: &[ModeRow]) -> String {
    let mut s = format!(
        "{:>3}  {:>10} {:>8} {:>10} {:<7}   {:>10} {:>8} {:>10} {:<10}\n",
        "#", "lin f Hz", "lin ζ", "lin fd Hz", "shape", "mbs f Hz", "mbs ζ", "mbs fd Hz", "shape"
    );
    for i in 0..lin.len().max(non.len()) {
        let cell = |m: Option<&ModeRow>| match m {
            Some(m) => format!(
                "{:>10.4} {:>8.4} {:>10.4} {:<7}",
                m.frequency_hz, m.damping_ratio, m.damped_hz, m.dominant
            ),
            None => format!("{:>10} {:>8} {:>10} {:<7}", "", "", "", ""),
        };
        s += &format!(
            "{:>3}  {}   {}\n",
            i + 1,
            cell(lin.get(i)),
            cell(non.get(i))
        );
    }
    s
}

/// Runs the command; returns the text for stdout.
pub fn run(c: &Common, a: &ModesArgs) -> Result<String> {
    let (lin, non) = both(c)?;
    for (modes, model) in [(&lin, "linear 7-DOF model"), (&non, "29-body model")] {
        if let Some(m) = crate::checks::unstable(modes) {
            crate::warn::warn(format!(
                "{model}: unstable mode at static equilibrium ({:.3} Hz, ζ = {:.3}, dominated by {}): \
                 any run of it grows without bound",
                m.frequency_hz, m.damping_ratio, m.dominant
            ));
        }
    }
    if a.json {
        return serde_json::to_string_pretty(
            &serde_json::json!({ "linear": lin, "nonlinear": non }),
        )
        .map_err(CliError::model("JSON"));
    }
    Ok(format!(
        "natural modes about static equilibrium (f undamped, fd damped, ζ damping ratio)\n{}",
        table(&lin, &non)
    ))
}
