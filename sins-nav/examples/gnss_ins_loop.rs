//! The real-time GNSS/INS loop on the chain, as a POS embeds it (the README's example): raw
//! samples in, each fix pushed as soon as the receiver has it, the state and its sigma at whole
//! seconds. The tool for recorded logs is `sins integrate`.
//!
//! ```sh
//! cargo run --release -p sins-nav --example gnss_ins_loop
//! ```

use sins_io::read_increments_csv;
use sins_io::{ConfigFile, read_gnss_csv};
use sins_model::frames::{Rfu, Vector};
use sins_model::{BodySample, Corrected, EnuRfu, EulerAngles, ImuModel};
use sins_nav::filter::GnssIns;
use sins_nav::{CompensatedNavigator, Config, NavState, Navigator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/data");
    let imu = read_increments_csv(format!("{data}/drive_tactical.csv"))?;
    let gnss = read_gnss_csv(format!("{data}/drive_gnss.csv"))?;
    let settings = ConfigFile::read(format!("{data}/drive_filter.json"))?.filter_config::<Rfu>()?;
    let (lat, lon) = (40f64.to_radians(), 116f64.to_radians());
    let start =
        NavState::from_euler::<EnuRfu>(0, lat, lon, 0.0, Vector::zeros(), EulerAngles::default())?;
    let filter = GnssIns::new(Config::at_rate(50.0), start, settings)?;
    // The samples are compensated already: a POS puts its temperature compensator here.
    let compensator = Corrected::new(ImuModel::ideal(), ImuModel::ideal());
    let mut chain = CompensatedNavigator::<_, EnuRfu, _>::new(compensator, Navigator::new(filter));
    let (mut fixes, mut second_ns) = (gnss.epochs.iter().peekable(), 1_000_000_000);
    // The first row is the start (streaming contract of `sins_model::ImuSample`).
    for raw in &imu.samples[1..] {
        chain.push(&BodySample::<Rfu>::new(*raw));
        let now = chain.state().time_ns();
        while let Some(fix) = fixes.next_if(|f| f.time_ns <= now + 200_000_000) {
            chain.push_gnss(fix)?; // validated now, applied at its own time
        }
        while let Some(report) = chain.take_held_report() {
            if !report.accepted {
                eprintln!("fix at {} ns rejected: {report:?}", report.time_ns);
            }
        }
        if now >= second_ns && second_ns % 60_000_000_000 == 0 {
            let at = chain.state_at(second_ns)?;
            println!(
                "{:4} s: {:.8}° {:.8}° ±{:.3} m",
                second_ns / 1_000_000_000,
                at.state.lat_rad().to_degrees(),
                at.state.lon_rad().to_degrees(),
                at.sigmas.position_enu_m.xy().norm()
            );
        }
        if now >= second_ns {
            second_ns += 1_000_000_000;
        }
    }
    Ok(())
}
