//! The scenario of a command line: the common options checked and turned into a
//! [`study::Scenario`] (the track read from `--track` or the embedded one, the
//! default end time from the vehicle's tyres).

use study::{Integrator, Scenario};

use crate::cli::Common;
use crate::error::{CliError, Result};

/// The integrator settings of `--method`, `--rtol` and `--atol`.
pub fn integrator(c: &Common) -> Integrator {
    Integrator {
        method: c.method.method(),
        rtol: c.rtol,
        atol: c.atol,
    }
}

/// Checks the common options and loads the track. Without `--t-end`, the end
/// time follows from the track, the speed and the vehicle's tyres
/// ([`study::default_t_end`]).
pub fn from_common(c: &Common) -> Result<Scenario> {
    let integrator = integrator(c);
    Scenario::check_settings(c.speed, c.sample_rate, c.t_end, &integrator)?;
    let (track, track_source) = match &c.track {
        Some(p) => {
            // Read here for the error's wording; `from_file` resolves the
            // track's CSV paths against the track file's directory.
            crate::output::read_text(p)?;
            let t = road::Track::from_file(p).map_err(|source| CliError::Road {
                context: p.display().to_string(),
                source,
            })?;
            (t, p.display().to_string())
        }
        None => (
            road::Track::skoda_vyzkum(),
            "embedded ŠKODA VÝZKUM test track".to_string(),
        ),
    };
    let mut sc = Scenario::new(
        track,
        track_source,
        c.speed,
        c.sample_rate,
        c.t_end,
        integrator,
    )?;
    if sc.t_end_default {
        sc = sc.with_tyres(&crate::models::tyres(c)?)?;
    }
    Ok(sc)
}
