//! The generated Rust of every bundled model, formatted, as a review artefact: a model change
//! shows up as a readable diff of equations and solver code.

use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::load_file;

fn generated(file: &str) -> String {
    let model = load_file(std::path::Path::new(file)).expect("bundled model loads");
    let d = derive(&model).expect("derives");
    let name = ridegen_codegen::type_name_for(&model.name);
    ridegen_codegen::generate_pretty(&d, &name, &ridegen_codegen::Options::default()).expect("generates")
}

#[test]
fn generated_code_of_bundled_models() {
    let mut settings = insta::Settings::clone_current();
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        for model in ["quarter_car", "tractor_semitrailer", "tractor_suspended_cab"] {
            let code = generated(&format!("models/{model}.yaml"));
            insta::assert_snapshot!(format!("generated_{model}"), code);
        }
        // The nonlinear elements' generated rows and laws (lift-off, bound/rebound and table
        // dampers, stops).
        let code = generated("tests/models/nonlinear_truck.yaml");
        insta::assert_snapshot!("generated_nonlinear_truck", code);
    });
}

#[test]
fn generated_code_is_deterministic() {
    assert_eq!(
        generated("models/tractor_semitrailer.yaml"),
        generated("models/tractor_semitrailer.yaml")
    );
}
