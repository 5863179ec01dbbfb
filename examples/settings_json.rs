//! Prints every settings struct's defaults (and presets) as JSON: the source of the tables
//! in docs/settings.md (`cargo run --example settings_json`).

fn main() -> Result<(), pdr::Error> {
    let v = serde_json::json!({
        "step": pdr::steps::DetectorSettings::preset("default")?,
        "step_thesis": pdr::steps::DetectorSettings::preset("thesis")?,
        "attitude": pdr::attitude::EkfSettings::preset("default")?,
        "attitude_thesis": pdr::attitude::EkfSettings::preset("thesis")?,
        "pf": pdr::filter::PfSettings::default(),
        "sim": pdr::sim::SimSettings::default(),
    });
    println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    Ok(())
}
