//! The command line: subcommands and the options common to all of them.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Vertical dynamics of the ŠKODA 21 Tr trolleybus on an obstacle track: a linear
/// analytical 7-DOF model against a nonlinear 29-body multibody model
/// (Polach et al. 2009, section 4), and more.
///
/// With no subcommand, runs `study` on the embedded defaults.
#[derive(Debug, Parser)]
#[command(name = "tbus", version, about, long_about = None, allow_negative_numbers = true)]
pub struct Cli {
    /// Options shared by all subcommands.
    #[command(flatten)]
    pub common: Common,
    /// Output directory of the default study when no subcommand is given
    /// (`tbus --out DIR` is `tbus study --out DIR`; default `out`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// What to do (default: `study`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Options every subcommand understands.
#[derive(Debug, Clone, Args)]
pub struct Common {
    /// Vehicle data file (TOML, `trolleybus::VehicleData` schema); default: the
    /// embedded ŠKODA 21 Tr reference data.
    #[arg(long, global = true, value_name = "FILE")]
    pub vehicle: Option<PathBuf>,
    /// Track file (TOML, `road::Track` schema); default: the ŠKODA VÝZKUM test track.
    #[arg(long, global = true, value_name = "FILE")]
    pub track: Option<PathBuf>,
    /// Constant driving speed (km/h), in (0, 200].
    #[arg(
        long,
        global = true,
        value_name = "KMH",
        default_value_t = 40.0,
        allow_hyphen_values = true
    )]
    pub speed: f64,
    /// Output sample rate (Hz), in [10, 20000].
    #[arg(
        long = "sample-rate",
        global = true,
        value_name = "HZ",
        default_value_t = 1000.0
    )]
    pub sample_rate: f64,
    /// End time of the simulation (s), in (0, 600]. Default: the last obstacle
    /// passed by the rearmost tyre plus 3.5 s of free decay, rounded up to a whole
    /// second (9 s for the ŠKODA VÝZKUM track at 40 km/h); 9 s on a flat road.
    #[arg(
        long = "t-end",
        global = true,
        value_name = "S",
        allow_hyphen_values = true
    )]
    pub t_end: Option<f64>,
    /// Integrator of the 29-body and model-file runs (the 7-DOF model is
    /// analytical and needs none).
    #[arg(long, global = true, value_enum, default_value_t = MethodArg::Dopri5)]
    pub method: MethodArg,
    /// Relative tolerance of those runs, in [1e-13, 1e-2].
    #[arg(
        long,
        global = true,
        value_name = "TOL",
        default_value_t = 1e-6,
        allow_hyphen_values = true
    )]
    pub rtol: f64,
    /// Absolute tolerance of those runs (in the state's units: m, rad, m/s,
    /// rad/s), in [1e-15, 1e-2]. Default: 1e-6 for the 29-body vehicle
    /// (within 1.1e-6 m of a converged run on the test track), the engine's
    /// 1e-9 for a model file.
    #[arg(long, global = true, value_name = "TOL", allow_hyphen_values = true)]
    pub atol: Option<f64>,
}

/// Time integrator of the multibody runs (`mbs::ode::Method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Dormand–Prince 5(4), explicit (the default: fastest on the trolleybus).
    Dopri5,
    /// ESDIRK4(3)6L\[2\]SA, implicit, L-stable.
    Esdirk,
    /// Variable-order NDF/BDF (orders 1–5), implicit.
    Bdf,
}

impl MethodArg {
    /// The engine's method.
    pub fn method(self) -> mbs::ode::Method {
        match self {
            MethodArg::Dopri5 => mbs::ode::Method::Dopri5,
            MethodArg::Esdirk => mbs::ode::Method::Esdirk,
            MethodArg::Bdf => mbs::ode::Method::Bdf,
        }
    }

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MethodArg::Dopri5 => "dopri5",
            MethodArg::Esdirk => "esdirk",
            MethodArg::Bdf => "bdf",
        }
    }
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Both models over the track: CSV, SVG plots, report.md and report.json.
    Study(StudyArgs),
    /// The linear analytical 7-DOF model alone, as CSV.
    Linear(LinearArgs),
    /// The multibody model alone (a trolleybus variant or any `mbs` model file), as CSV.
    Mbs(MbsArgs),
    /// The kinematic excitation h, ḣ of every tyre, as CSV.
    Excitation(ExcitationArgs),
    /// Natural frequencies and damping ratios of both models.
    Modes(ModesArgs),
    /// Comparison metrics of two histories (CSV files with a `t` column).
    Compare(CompareArgs),
    /// Each nonlinearity made linear on its own: effect on extremes and decay, ranked.
    Influence(InfluenceArgs),
    /// Speeds and vehicle parameters over a grid, in parallel, as CSV.
    Sweep(SweepArgs),
    /// Every output channel (`--outputs`) with its unit, meaning and models.
    Outputs(OutputsArgs),
    /// Welch power spectral density of columns of a history (any tbus CSV), as CSV.
    Psd(PsdArgs),
    /// Stationary response of the 7-DOF model to an ISO 8608 random road: PSDs
    /// and RMS of every channel, exactly from H(iω) (no time simulation).
    Spectral(SpectralArgs),
    /// Transmissibility per metre of road height of every channel of the 7-DOF
    /// model and/or the 29-body model linearised at static equilibrium (CSV + SVG).
    Frf(FrfArgs),
    /// The study over plausible vehicles (the data file's `[[uncertainty]]`
    /// ranges): fractions of the paper's conclusions, metric distributions,
    /// Sobol indices.
    Uncertainty(UncertaintyArgs),
    /// report.html (plots and the model moving) of an existing `tbus study` directory.
    Report(ReportArgs),
}

/// `tbus uncertainty`.
#[derive(Debug, Clone, Args)]
pub struct UncertaintyArgs {
    /// Vehicles to sample; with --sobol-indices the base rows N of the Saltelli
    /// design (N·(k + 2) vehicles for k parameters).
    #[arg(long, default_value_t = 64)]
    pub samples: usize,
    /// Seed of the design (and of the bootstrap).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How the unit-cube points are drawn (`--method` is the global integrator option).
    #[arg(long, value_enum, default_value_t = SamplingMethod::Lhs)]
    pub sampling: SamplingMethod,
    /// Which models run per vehicle (the conclusions need both).
    #[arg(long, value_enum, default_value_t = UncertaintyModels::Both)]
    pub models: UncertaintyModels,
    /// Compute first-order and total Sobol indices (Saltelli design).
    #[arg(long = "sobol-indices")]
    pub sobol_indices: bool,
    /// Also check the paper's influence rankings (four more 29-body runs per vehicle).
    #[arg(long)]
    pub rankings: bool,
    /// Allow `[[uncertainty]]` entries on public items.
    #[arg(long = "vary-public")]
    pub vary_public: bool,
    /// Bootstrap resamples of the Sobol-index intervals (≥ 10).
    #[arg(long, default_value_t = 200)]
    pub bootstrap: usize,
    /// Linear-only control vehicles per vehicle (the control variate of the
    /// 29-body means; 0: none; with --models both only).
    #[arg(long = "control-factor", default_value_t = 10)]
    pub control_factor: usize,
    /// Worker threads (0: one per core; at most 4 per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Output directory, replaced whole in one step.
    #[arg(long, value_name = "DIR", default_value = "uncertainty")]
    pub out: PathBuf,
}

/// Sampling designs of `tbus uncertainty`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SamplingMethod {
    /// Latin hypercube.
    Lhs,
    /// Owen-scrambled Sobol sequence.
    Sobol,
}

/// Models of `tbus uncertainty`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UncertaintyModels {
    /// The linear 7-DOF model alone (metrics only, no conclusions).
    Linear,
    /// Both models.
    Both,
}

/// `tbus report RUN_DIR` (give the run's `--vehicle` and scenario options again:
/// the 3D scene and the mode shapes are rebuilt from them).
#[derive(Debug, Clone, Args)]
pub struct ReportArgs {
    /// The directory a `tbus study` wrote.
    #[arg(value_name = "RUN_DIR")]
    pub run_dir: PathBuf,
    /// Output file (default: RUN_DIR/report.html).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// `tbus spectral` (speed: the global `--speed`).
#[derive(Debug, Clone, Args)]
pub struct SpectralArgs {
    /// ISO 8608 road class, A–H (class centre Gd(n0)).
    #[arg(long, value_name = "A–H")]
    pub class: String,
    /// Lowest spatial frequency (cycles/m).
    #[arg(
        long = "n-min",
        value_name = "PER_M",
        default_value_t = 0.011,
        allow_hyphen_values = true
    )]
    pub n_min: f64,
    /// Highest spatial frequency (cycles/m).
    #[arg(
        long = "n-max",
        value_name = "PER_M",
        default_value_t = 2.83,
        allow_hyphen_values = true
    )]
    pub n_max: f64,
    /// Waviness w of Gd(n) = Gd(n0)·(n/n0)^−w.
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    pub waviness: f64,
    /// Number of frequencies (logarithmic over [v·n_min, v·n_max]).
    #[arg(long, default_value_t = 2000)]
    pub points: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Output CSV file of the PSDs.
    #[arg(long, value_name = "FILE", default_value = "spectral.csv")]
    pub out: PathBuf,
    /// Which model: `linear` (the exact 7-DOF H(iω)), `nonlinear` (the 29-body
    /// model linearised about static equilibrium, tyres in contact) or `both`
    /// (PSD columns prefixed `linear_` and `nonlinear_`; JSON
    /// `nonlinear_channels`).
    #[arg(long, value_enum, default_value_t = FrfModels::Linear)]
    pub model: FrfModels,
    /// SVG plot of the vertical accelerations' PSDs (log-log, peaks shaded);
    /// default: the CSV's path with the extension `.svg`.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// `tbus frf` (speed: the global `--speed`).
#[derive(Debug, Clone, Args)]
pub struct FrfArgs {
    /// Road input: `in-phase` (both tracks), `anti-phase` (left up, right down:
    /// roll) or `tyre:NAME` (one tyre alone, e.g. `tyre:31`).
    #[arg(long, default_value = "in-phase")]
    pub input: String,
    /// Number of frequencies (logarithmic over 0.1–100 Hz).
    #[arg(long, default_value_t = 400)]
    pub points: usize,
    /// Which model: `linear` (the exact 7-DOF H(iω)), `nonlinear` (the 29-body
    /// model linearised about static equilibrium, tyres in contact) or `both`
    /// (columns prefixed `linear_` and `nonlinear_`).
    #[arg(long, value_enum, default_value_t = FrfModels::Linear)]
    pub model: FrfModels,
    /// Output CSV file.
    #[arg(long, value_name = "FILE", default_value = "frf.csv")]
    pub out: PathBuf,
    /// SVG plot of the vertical accelerations' |H| (log-log; peaks of |H|,
    /// i.e. the resonances and for in-/anti-phase input the wheelbase filter's
    /// maxima, shaded); default: the CSV's path with the extension `.svg`.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// Models of `tbus frf` and `tbus spectral`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FrfModels {
    /// The linear 7-DOF model (exact H(iω)).
    Linear,
    /// The 29-body model linearised about static equilibrium.
    Nonlinear,
    /// Both, side by side.
    Both,
}

/// `tbus psd`.
#[derive(Debug, Clone, Args)]
pub struct PsdArgs {
    /// The history (CSV with a uniform `t` column; `#` lines are comments).
    pub file: PathBuf,
    /// Only these columns (comma-separated); default: every column after `t`.
    #[arg(long, value_delimiter = ',')]
    pub columns: Vec<String>,
    /// Segment length (samples, ≥ 2); default: the largest power of two that
    /// fits four times in the record.
    #[arg(long, value_name = "N")]
    pub segment: Option<usize>,
    /// Output CSV file: `f` (Hz) and the PSD of each column.
    #[arg(long, value_name = "FILE", default_value = "psd.csv")]
    pub out: PathBuf,
}

/// Output channels asked for with `--outputs`.
#[derive(Debug, Clone, Default, Args)]
pub struct OutputsSel {
    /// Output channels added as CSV columns after the paper's columns
    /// (comma-separated names from `tbus outputs`, or `all`).
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub outputs: Vec<String>,
}

/// `tbus outputs`.
#[derive(Debug, Clone, Args)]
pub struct OutputsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `tbus study`.
#[derive(Debug, Clone, Args)]
pub struct StudyArgs {
    /// Output directory, replaced whole in one step (created if only it is missing;
    /// an existing one may hold only an earlier result).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Extra output channels of both histories.
    #[command(flatten)]
    pub outputs: OutputsSel,
}

/// `tbus linear`.
#[derive(Debug, Clone, Args)]
pub struct LinearArgs {
    /// A 7-DOF parameter file (`linear7::Params` TOML); default: derived from the vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Output CSV file (its directory is created if only it is missing).
    #[arg(long, value_name = "FILE", default_value = "linear.csv")]
    pub out: PathBuf,
    /// Extra output channels.
    #[command(flatten)]
    pub outputs: OutputsSel,
}

/// Which simplification of the multibody trolleybus to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum VariantArg {
    /// The full nonlinear model (the paper's multibody model).
    Nonlinear,
    /// Every element linearised about static equilibrium, tyres never lift off.
    Linear,
    /// Only the dampers linear.
    LinearDampers,
    /// Only the air springs linear (no stops).
    LinearAirSprings,
    /// Only the tyre radial stiffness linear.
    LinearTyreStiffness,
    /// Only the tyre lift-off suppressed (tyres may pull).
    NoLiftOff,
}

/// `tbus mbs`.
#[derive(Debug, Clone, Args)]
pub struct MbsArgs {
    /// Variant of the trolleybus model.
    #[arg(long, value_enum, default_value_t = VariantArg::Nonlinear, conflicts_with = "model")]
    pub variant: VariantArg,
    /// A generic `mbs` model file instead of the trolleybus; its outputs become the columns.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// With --model: start from the static equilibrium on a flat road (found by
    /// Newton from the file's q0) instead of the file's q0/v0.
    #[arg(long, requires = "model")]
    pub equilibrium: bool,
    /// Output CSV file (its directory is created if only it is missing).
    #[arg(long, value_name = "FILE", default_value = "nonlinear.csv")]
    pub out: PathBuf,
    /// Extra output channels of the trolleybus (not with --model, whose columns
    /// are its own outputs).
    #[command(flatten)]
    pub outputs: OutputsSel,
}

/// `tbus excitation`.
#[derive(Debug, Clone, Args)]
pub struct ExcitationArgs {
    /// Output CSV file (its directory is created if only it is missing).
    #[arg(long, value_name = "FILE", default_value = "excitation.csv")]
    pub out: PathBuf,
}

/// `tbus modes`.
#[derive(Debug, Clone, Args)]
pub struct ModesArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `tbus compare`.
#[derive(Debug, Clone, Args)]
pub struct CompareArgs {
    /// Reference history (CSV with a `t` column).
    pub a: PathBuf,
    /// History compared with it (CSV with a `t` column).
    pub b: PathBuf,
    /// Only these columns (comma-separated); default: every column the two share.
    #[arg(long, value_delimiter = ',')]
    pub columns: Vec<String>,
    /// Largest time shift searched (s).
    #[arg(
        long = "max-lag",
        value_name = "S",
        default_value_t = 0.5,
        allow_hyphen_values = true
    )]
    pub max_lag: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `tbus influence`.
#[derive(Debug, Clone, Args)]
pub struct InfluenceArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the table as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// `tbus sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Speeds (km/h), comma-separated; default: the `--speed` value alone.
    #[arg(long, value_delimiter = ',', value_name = "KMH")]
    pub speeds: Vec<f64>,
    /// A vehicle parameter and its values, `PATH=v1,v2,…` (dotted path into the
    /// vehicle data file, `[i]` for array elements, e.g.
    /// `tables.damper_front.scale=0.8,1,1.2` scales the whole front damper table,
    /// `tyre_models.front.damping=800,1000,1200`, `bodies.car_body.mass=8000,8500`);
    /// repeat for a grid.
    #[arg(long = "param", value_name = "PATH=V1,V2,…")]
    pub params: Vec<String>,
    /// Which models to run per grid point.
    #[arg(long, value_enum, default_value_t = SweepModels::Both)]
    pub models: SweepModels,
    /// Output file (rows in grid order; an interrupted sweep keeps its finished rows
    /// in FILE.partial).
    #[arg(long, value_name = "FILE", default_value = "sweep.csv")]
    pub out: PathBuf,
    /// Skip the points already in FILE.partial (or in FILE) of an earlier run of the
    /// same sweep.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads (0: one per core; at most 4 per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Run only the K-th of N interleaved slices of the grid, `K/N` with
    /// 0 ≤ K < N: grid point i belongs to shard i mod N (a Slurm job array's
    /// `--array=0-(N-1)` with `--shard $SLURM_ARRAY_TASK_ID/N`); join the parts
    /// with `tbus sweep merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// `merge`: join shard files.
    #[command(subcommand)]
    pub action: Option<SweepAction>,
}

impl SweepArgs {
    /// The file this command writes (the merged file for `sweep merge`).
    pub fn out_file(&self) -> &PathBuf {
        match &self.action {
            Some(SweepAction::Merge(m)) => &m.out,
            None => &self.out,
        }
    }
}

/// Subcommands of `tbus sweep`.
#[derive(Debug, Clone, Subcommand)]
pub enum SweepAction {
    /// Join the shard files of one sweep (`tbus sweep --shard K/N`) into one file in
    /// grid order; refuses parts of different grids, missing and duplicated points.
    Merge(MergeArgs),
}

/// `tbus sweep merge`.
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The shard files (any order).
    #[arg(required = true, value_name = "PARTS")]
    pub parts: Vec<PathBuf>,
    /// Output file: the sweep's rows in grid order, as the unsharded sweep writes them.
    #[arg(long, value_name = "FILE", default_value = "sweep.csv")]
    pub out: PathBuf,
}

/// Models of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SweepModels {
    /// The linear 7-DOF model.
    Linear,
    /// The nonlinear multibody model.
    Nonlinear,
    /// Both.
    Both,
}
