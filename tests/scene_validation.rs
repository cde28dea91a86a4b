//! Invariant: every invalid scene is refused before anything runs, with a message that names
//! the offending key (and, for values, the value and what is allowed).
//! Catches: a check that is missing, an error that says "invalid scene" without saying where,
//! a NaN or infinity that slips through a `> 0` test, a panic instead of an error.

use pdamp::dem::stability::check_time_step;
use pdamp::scene::{Scene, PAPER_SCENE};

/// Replace the first line starting with `key =` by `key = value` (within the paper scene).
fn with(key: &str, value: &str) -> String {
    let mut out = String::new();
    let mut done = false;
    for line in PAPER_SCENE.lines() {
        if !done && line.trim_start().starts_with(&format!("{key} =")) {
            out.push_str(&format!("{key} = {value}\n"));
            done = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(done, "test bug: key {key} not in the paper scene");
    out
}

fn error_of(text: &str) -> String {
    match Scene::from_toml(text) {
        Ok(_) => panic!("scene accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_paper_scene_is_valid() {
    let s = Scene::paper();
    assert_eq!(s.particles.count, 250);
    check_time_step(&s).unwrap();
}

#[test]
fn each_bad_value_names_its_key() {
    let cases: &[(&str, &str, &str, &str)] = &[
        ("radius_m", "-0.003", "particles.radius_m", "> 0"),
        ("radius_m", "nan", "particles.radius_m", "finite"),
        ("density_kg_m3", "inf", "particles.density_kg_m3", "finite"),
        (
            "youngs_modulus_pa",
            "0.0",
            "particles.youngs_modulus_pa",
            "> 0",
        ),
        (
            "poisson_ratio",
            "0.5",
            "particles.poisson_ratio",
            "(−1, 0.5)",
        ),
        // Both ends of the open interval (−1 itself is refused too).
        (
            "poisson_ratio",
            "-1.0",
            "particles.poisson_ratio",
            "(−1, 0.5)",
        ),
        ("count", "100000", "particles.count", "fit in this box"),
        ("normal_damping", "-1.0", "contact.normal_damping", "≥ 0"),
        ("shear_damping", "nan", "contact.shear_damping", "finite"),
        ("friction", "-0.3", "contact.friction", "≥ 0"),
        ("lx_m", "0.005", "box.lx_m", "diameter"),
        ("lz_m", "-1.0", "box.lz_m", "> 0"),
        ("mass_kg", "0.0", "primary.mass_kg", "> 0"),
        ("stiffness_n_m", "-5.0", "primary.stiffness_n_m", "≥ 0"),
        ("damping_n_s_m", "inf", "primary.damping_n_s_m", "finite"),
        ("amplitude_m", "-0.1", "excitation.amplitude_m", "≥ 0"),
        ("frequency_hz", "0.0", "excitation.frequency_hz", "> 0"),
        ("gravity_m_s2", "nan", "physics.gravity_m_s2", "finite"),
        (
            "output_interval_s",
            "1e-9",
            "run.output_interval_s",
            "run.dt_s",
        ),
        (
            "max_overlap_fraction",
            "1.5",
            "run.max_overlap_fraction",
            "(0, 1)",
        ),
        ("duration_s", "-1.0", "run.duration_s", "≥ 0"),
        (
            "settle_kinetic_energy_j",
            "0.0",
            "prepare.settle_kinetic_energy_j",
            "> 0",
        ),
        (
            "settle_max_s",
            "0.1",
            "prepare.settle_max_s",
            "prepare.settle_min_s",
        ),
    ];
    for (key, value, full, allowed) in cases {
        let msg = error_of(&with(key, value));
        assert!(
            msg.contains(full),
            "{key} = {value}: message does not name `{full}`: {msg}"
        );
        assert!(
            msg.contains(allowed),
            "{key} = {value}: message does not say what is allowed ({allowed}): {msg}"
        );
    }
}

#[test]
fn run_dt_above_the_stability_bound_names_the_key() {
    let mut s = Scene::paper();
    s.run.dt_s = 1e-5;
    let msg = check_time_step(&s).unwrap_err().to_string();
    assert!(
        msg.contains("run.dt_s") && msg.contains("stability bound"),
        "{msg}"
    );
}

#[test]
fn unknown_and_missing_keys_are_named() {
    let unknown = PAPER_SCENE.replace("friction = 0.3", "friction = 0.3\nfricton_typo = 1.0");
    let msg = error_of(&unknown);
    assert!(msg.contains("fricton_typo"), "{msg}");
    let missing = PAPER_SCENE.replace("poisson_ratio = 0.28\n", "");
    let msg = error_of(&missing);
    assert!(msg.contains("poisson_ratio"), "{msg}");
    let wrong_type = with("count", "\"many\"");
    assert!(error_of(&wrong_type).contains("count"));
    let bad_enum = with("clamp", "\"sometimes\"");
    let msg = error_of(&bad_enum);
    assert!(msg.contains("clamp") || msg.contains("sometimes"), "{msg}");
}

/// A box of 1e300 m for grains of 1e-300 m: the lattice capacity saturates instead of
/// overflowing (a panic in a debug build, a wrapped, wrong capacity in release), and the scene
/// reads (found by reading the readers for the fuzz campaign, issue 8).
#[test]
fn an_astronomical_box_does_not_overflow_the_lattice_count() {
    let text = pdamp::scene::PAPER_SCENE
        .replace("radius_m = 0.003", "radius_m = 1e-300")
        .replace("lx_m = 0.03675", "lx_m = 1e300");
    assert!(text.contains("1e300") && text.contains("1e-300"));
    let scene = pdamp::scene::Scene::from_toml(&text).unwrap();
    assert_eq!(scene.lattice_capacity(), usize::MAX);
}
