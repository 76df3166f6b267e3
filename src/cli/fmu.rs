//! `ridegen fmu`: a model as an FMI 3.0 co-simulation FMU (`docs/fmi.md`).
//!
//! The archive holds `modelDescription.xml` (written by `ridegen_fmu::description` from the
//! variable list the library uses), `resources/model.yaml` (the model file, byte for byte),
//! `resources/start-values.txt` (every parameter's start value, `--set` applied) and the
//! `ridegen-fmu` shared library as `binaries/<platform>/<modelIdentifier>.<ext>`. The library
//! is generic: it reads and derives the model at instantiation.

use super::{Format, ModelArgs, Reported, emit, fail, prepare};
use ridegen_cli::report::json::{self, named, pretty};
use ridegen_fmu::description::{self, Options};
use ridegen_fmu::instance::{MODEL_FILE, STARTS_FILE};
use ridegen_fmu::variables::{Role, Variables};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The environment variable that names the FMU library when `--binary` is not given.
pub const LIBRARY_ENV: &str = "RIDEGEN_FMU_LIBRARY";

/// The library's file name on this platform (`libridegen_fmu.so` on Linux).
fn library_file_name() -> String {
    format!(
        "{}ridegen_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

/// The FMI 3.0 platform tuple of this build (`x86_64-linux`, `aarch64-darwin`, …).
fn platform() -> String {
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        os => os,
    };
    format!("{}-{os}", std::env::consts::ARCH)
}

/// Where the library is: `--binary`, else `$RIDEGEN_FMU_LIBRARY`, else beside this executable
/// (cargo puts `libridegen_fmu.so` next to `ridegen` in the same target folder). An absent or
/// foreign file is an error saying how to build it.
fn locate_library(binary: Option<&Path>) -> Result<(PathBuf, Vec<u8>), Reported> {
    let build = "build it with `cargo build --release -p ridegen-fmu` (or without --release for a \
                 debug ridegen: the library is looked for beside the ridegen executable), or give \
                 its path with --binary PATH or RIDEGEN_FMU_LIBRARY";
    let (path, origin) = if let Some(b) = binary {
        (b.to_path_buf(), "--binary".to_string())
    } else if let Some(env) = std::env::var_os(LIBRARY_ENV).filter(|v| !v.is_empty()) {
        (PathBuf::from(env), format!("${LIBRARY_ENV}"))
    } else {
        let exe = std::env::current_exe()
            .map_err(|e| fail(format!("cannot locate the ridegen executable: {e}; {build}")))?;
        let dir = exe.parent().map(Path::to_path_buf).unwrap_or_default();
        (dir.join(library_file_name()), format!("beside {}", exe.display()))
    };
    if !path.exists() {
        return Err(fail(format!(
            "the FMU library {} ({origin}) does not exist; {build}",
            path.display()
        )));
    }
    // The input policy: a regular file (a FIFO is refused, never opened) of bounded size.
    let bytes = ridegen_model_spec::source::read_bytes(&path, MAX_LIBRARY_BYTES)
        .map_err(|e| fail(format!("the FMU library ({origin}): {e}")))?;
    // A cheap guard against packing the wrong file: the library exports the FMI entry points.
    let marker = b"fmi3InstantiateCoSimulation";
    if !bytes.windows(marker.len()).any(|w| w == marker) {
        return Err(fail(format!(
            "{} ({origin}) is not the ridegen FMU library (it does not export \
             fmi3InstantiateCoSimulation); {build}",
            path.display()
        )));
    }
    Ok((path, bytes))
}

/// The largest FMU library packed: 1 GiB (a release build is a few MiB).
const MAX_LIBRARY_BYTES: u64 = 1 << 30;

/// Settings of the FMU's default experiment.
pub struct Experiment {
    /// Communication step, s.
    pub step: f64,
    /// Stop time, s.
    pub stop_time: f64,
}

pub fn fmu_command(
    args: &ModelArgs,
    out: &Path,
    binary: Option<&Path>,
    experiment: &Experiment,
) -> Result<(), Reported> {
    if out.extension().and_then(|e| e.to_str()) != Some("fmu") {
        return Err(fail(format!("--out {}: an FMU file ends in .fmu", out.display())));
    }
    ridegen_analysis::output::check_output(out, &[&args.model]).map_err(|e| fail(format!("--out: {e}")))?;
    for (flag, value) in [("--step", experiment.step), ("--stop-time", experiment.stop_time)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(fail(format!(
                "{flag}: must be a positive finite number of seconds, got {}",
                ridegen_analysis::number::echo(value)
            )));
        }
    }
    let at = prepare(args)?;
    let (model, derivation, params) = (at.model(), at.derivation(), at.parameters());
    // The model must be steppable at the start values: the same evaluation the FMU makes.
    let numeric = at.interpreted().map_err(fail)?;
    ridegen_analysis::simulate::DenseStepper::new(&numeric, &[], experiment.step).ok_or_else(|| {
        fail(format!(
            "the model cannot be stepped at --step {}: M or the effective stiffness is not positive definite",
            experiment.step
        ))
    })?;
    let (library, lib_bytes) = locate_library(binary)?;
    // Never over the library it packs (nor the model).
    ridegen_analysis::output::check_output(out, &[&args.model, &library])
        .map_err(|e| fail(format!("--out: {e}")))?;
    let variables = Variables::of(model, derivation).map_err(fail)?;
    let yaml =
        ridegen_model_spec::source::read_bytes(&args.model, ridegen_model_spec::source::MAX_SOURCE_BYTES)
            .map_err(fail)?;
    let starts = description::start_values(params);
    let token = description::instantiation_token(&yaml, starts.as_bytes());
    let identifier = description::model_identifier(&model.name);
    let options = Options {
        model_identifier: identifier.clone(),
        token: token.clone(),
        step_size: experiment.step,
        stop_time: experiment.stop_time,
    };
    let xml = description::model_description(
        &model.name,
        model.description.as_deref(),
        &variables,
        params,
        &options,
    );
    let platform = platform();
    let binary_name = format!("binaries/{platform}/{identifier}{}", std::env::consts::DLL_SUFFIX);
    let write = |tmp: &Path| -> std::io::Result<()> {
        let file = std::fs::File::create(tmp)?;
        let mut zip = zip::ZipWriter::new(file);
        let deflated = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(0o644);
        let entries: [(&str, &[u8], u32); 4] = [
            ("modelDescription.xml", xml.as_bytes(), 0o644),
            (&format!("resources/{MODEL_FILE}"), &yaml, 0o644),
            (&format!("resources/{STARTS_FILE}"), starts.as_bytes(), 0o644),
            (&binary_name, &lib_bytes, 0o755),
        ];
        for (name, bytes, mode) in entries {
            zip.start_file(name, deflated.unix_permissions(mode))?;
            zip.write_all(bytes)?;
        }
        zip.finish()?;
        Ok(())
    };
    ridegen_analysis::output::write_atomic_with(out, write)
        .map_err(|e| fail(format!("cannot write {}: {e}", out.display())))?;
    let of = |pick: fn(Role) -> bool| {
        named(
            variables
                .list
                .iter()
                .filter(move |v| pick(v.role))
                .map(|v| (v.name.as_str(), v.value_reference)),
        )
    };
    match args.format {
        Format::Json => {
            let v = json::Fmu {
                fmu: out.display().to_string(),
                fmi_version: "3.0",
                interface: "co-simulation",
                model_identifier: &identifier,
                instantiation_token: &token,
                platform: &platform,
                library: library.display().to_string(),
                step_size_s: experiment.step,
                parameters: named(
                    params
                        .names()
                        .iter()
                        .map(String::as_str)
                        .zip(params.values().iter().copied()),
                ),
                inputs: of(|r| matches!(r, Role::Elevation(_) | Role::ElevationRate(_))),
                outputs: of(|r| matches!(r, Role::Output(_))),
            };
            emit(&format!("{}\n", pretty(&v)))?;
        }
        _ => {
            let count = |pick: fn(Role) -> bool| variables.list.iter().filter(|v| pick(v.role)).count();
            emit(&format!(
                "wrote {}: FMI 3.0 co-simulation FMU '{identifier}' for {platform} — {} tunable \
                 parameters, {} inputs (r_<contact> m, rd_<contact> m/s at {} contact(s)), {} outputs; \
                 default step {} s; library {}\n",
                out.display(),
                count(|r| matches!(r, Role::Parameter(_))),
                2 * variables.contacts,
                variables.contacts,
                count(|r| matches!(r, Role::Output(_))),
                experiment.step,
                library.display()
            ))?;
        }
    }
    Ok(())
}
