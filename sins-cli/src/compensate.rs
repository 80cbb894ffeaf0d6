//! Compensates raw increments by the temperature model of a calibration's node table.
//!
//! ```sh
//! sins compensate --imu RAW.csv --nodes NODES.json [--model pwl] [--out-of-range limited] \
//!     [--accept-gaps] --out IMU.csv
//! ```
//!
//! `RAW.csv`: an increments CSV of raw sensor output with its `temperature_c` column, in the
//! body axes the calibration used. `NODES.json`: the node table `sins calibrate` writes. The
//! gyro bias, accelerometer bias and accelerometer scale factor vary with temperature (the
//! paper's parameter set), through `--model` (default the paper's piecewise-linear
//! interpolation, docs/temperature.md §3.3). `IMU.csv`: the compensated increments with the
//! same times and temperatures, every float in its shortest round-trip form, written
//! atomically, ready for `sins navigate` and `sins integrate`.
//!
//! A sample the model cannot compensate (no temperature, a non-finite value) stops the run with
//! its time named, exit status 1 and no output: a hole in the output would be silent data loss.
//! Samples outside the node range are compensated by the `--out-of-range` policy and counted on
//! stderr.

use std::path::PathBuf;

use clap::ValueEnum;
use sins_io::{CsvGaps, read_increments_csv_with, write_increments_csv};
use sins_io::{
    check_distinct, check_output_path, remove_partial_files_on_signal, write_atomically,
};
use sins_model::{CompensationFlags, Compensator, IncrementSample};
use sins_tempcomp::{CloseNodes, ModelSpec, OutOfRange, ParameterSet};

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    /// Piecewise-linear interpolation between the nodes (the paper's method).
    Pwl,
    /// A least-squares line (the paper's baseline).
    Linear,
    /// A least-squares cubic.
    Cubic,
    /// A Gaussian RBF network.
    Rbf,
    /// Monotone cubic Hermite interpolation.
    Pchip,
}

#[derive(Clone, Copy, ValueEnum)]
enum RangeArg {
    /// Hold the end node's values.
    Clamp,
    /// Extend the end segments up to 5 °C beyond the nodes, then hold.
    Limited,
    /// Extend the end segments without limit.
    Extrapolate,
}

/// Compensates raw increments (with their temperature) by a node table's temperature model.
#[derive(clap::Args)]
pub struct Args {
    /// The raw increments CSV, with its temperature_c column.
    #[arg(long, value_name = "RAW.csv")]
    imu: PathBuf,
    /// The calibration's node table.
    #[arg(long, value_name = "NODES.json")]
    nodes: PathBuf,
    /// The temperature model.
    #[arg(long, value_enum, default_value = "pwl")]
    model: ModelArg,
    /// Outside the nodes' temperature range.
    #[arg(long, value_enum, default_value = "limited")]
    out_of_range: RangeArg,
    /// Accept gaps and irregular time steps in the CSV (the rows are compensated as they are).
    #[arg(long)]
    accept_gaps: bool,
    /// The compensated increments CSV to write.
    #[arg(long, value_name = "IMU.csv")]
    out: PathBuf,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    remove_partial_files_on_signal();
    check_distinct(
        &[("--imu", &args.imu), ("--nodes", &args.nodes)],
        &[("--out", &args.out)],
    )?;
    check_output_path(&args.out)?;
    let table = sins_io::read_node_table(&args.nodes, ParameterSet::PAPER, CloseNodes::default())?;
    let model = match args.model {
        ModelArg::Pwl => ModelSpec::PiecewiseLinear,
        ModelArg::Linear => ModelSpec::Linear,
        ModelArg::Cubic => ModelSpec::Polynomial { degree: 3 },
        ModelArg::Rbf => ModelSpec::Rbf,
        ModelArg::Pchip => ModelSpec::Pchip,
    };
    let policy = match args.out_of_range {
        RangeArg::Clamp => OutOfRange::Clamp,
        RangeArg::Limited => OutOfRange::default(),
        RangeArg::Extrapolate => OutOfRange::Extrapolate,
    };
    let mut compensator = model.compensator(&table, policy)?;
    let gaps = if args.accept_gaps {
        CsvGaps::Accept
    } else {
        CsvGaps::Refuse
    };
    let raw = read_increments_csv_with(&args.imu, gaps)?;
    let (mut out_of_range, mut at_limit) = (0usize, 0usize);
    let mut rows: Vec<IncrementSample> = Vec::with_capacity(raw.samples.len());
    for (k, s) in raw.samples.iter().enumerate() {
        let c = compensator.compensate(s);
        if c.flags.output_invalid()
            || !c
                .sample
                .gyro
                .iter()
                .chain(c.sample.accel.iter())
                .all(|v| v.is_finite())
        {
            return Err(format!(
                "{}: the sample at {} s (data row {}) cannot be compensated ({}): nothing written",
                args.imu.display(),
                sins_io::format_ns_as_seconds(s.time_ns),
                k + 1,
                c.flags
            )
            .into());
        }
        out_of_range += c
            .flags
            .contains(CompensationFlags::TEMPERATURE_OUT_OF_RANGE) as usize;
        at_limit += c
            .flags
            .contains(CompensationFlags::EXTRAPOLATION_LIMIT_REACHED) as usize;
        rows.push(c.sample);
    }
    if out_of_range > 0 {
        eprintln!(
            "sins compensate: warning: {out_of_range} of {} samples outside the nodes' range {:.2}–{:.2} °C ({at_limit} beyond the extrapolation limit)",
            rows.len(),
            table.range_c().0,
            table.range_c().1,
        );
    }
    write_atomically(&args.out, |w| write_increments_csv(w, &rows, true))?;
    eprintln!(
        "sins compensate: {} samples compensated ({}) into {}",
        rows.len(),
        model.name(),
        args.out.display()
    );
    Ok(())
}
