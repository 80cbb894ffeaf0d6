//! Calibrates the shipped turntable session through the library (the tool is `sins calibrate`):
//! six temperature points, each four directions of whole table revolutions, least squares for
//! all 24 coefficients, then the node table the temperature compensator reads.
//!
//! ```sh
//! cargo run --release -p sins-calib --example calibrate_session
//! ```

use std::path::Path;

use sins_io::SessionFile;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/data/session.json"
    ));
    let session = SessionFile::read(path)?;
    let table = session.calibrate(path.parent().unwrap_or(Path::new(".")))?;
    for node in &table.nodes {
        let model = &node.node.model;
        println!(
            "{:6.1} °C: gyro bias z {:+.4} °/h, accel bias z {:+.1} µg, accel scale z {:.6}",
            node.node.temperature.degrees(),
            model.gyro.bias().z / sins_model::units::DEG_PER_H,
            model.accel.bias().z / sins_model::units::MICRO_G,
            model.accel.scale().z,
        );
    }
    Ok(())
}
