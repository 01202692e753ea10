//! Tests of the WebAssembly binding (`src/wasm.rs`) in headless Chromium:
//! `cargo test --target wasm32-unknown-unknown --no-default-features --test
//! wasm_binding` with `CHROMEDRIVER=/usr/bin/chromedriver` (scripts/test-web.sh).
//!
//! The binding must hand JavaScript exactly what the core computes, turn
//! every bad input into a JS `Error` with the core's message, and report
//! progress.
#![cfg(target_arch = "wasm32")]

use std::cell::RefCell;
use std::rc::Rc;

use shankgait::error_models::ErrorModel;
use shankgait::longitudinal::VisitSummary;
use shankgait::pipeline::{self, AnalysisOptions, InputFile, Inputs};
use shankgait::result::AnalysisResult;
use shankgait::simulator::{simulate, SimulationConfig};
use shankgait::wasm::{
    analyze, compare_visits, default_options, error_models, inspect, AnalysisInputs,
};
use wasm_bindgen::prelude::*;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

/// The bundled demo walk (1.1 m/s, realistic sensor errors) as canonical CSV.
fn example_csv() -> Vec<u8> {
    let walk = simulate(&SimulationConfig::example()).expect("the example simulation runs");
    shankgait::io::write_canonical_csv(Some(&walk.left), Some(&walk.right)).into_bytes()
}

/// The message of a JS error, as a page would show it.
fn message(error: JsError) -> String {
    js_sys::Error::from(JsValue::from(error))
        .message()
        .as_string()
        .unwrap_or_default()
}

fn two_leg(name: &str, bytes: Vec<u8>) -> AnalysisInputs {
    let mut inputs = AnalysisInputs::new();
    inputs
        .set("two_leg", name.to_string(), bytes)
        .map_err(message)
        .expect("two_leg is a slot");
    inputs
}

#[wasm_bindgen_test]
fn the_result_object_is_exactly_the_cores_result() {
    let csv = example_csv();
    let native = pipeline::analyze(
        &Inputs {
            two_leg: Some(InputFile {
                name: "walk.csv",
                bytes: &csv,
            }),
            left: None,
            right: None,
        },
        &AnalysisOptions::default(),
        &mut |_| {},
    )
    .expect("the core analyses the example");
    let handle = analyze(two_leg("walk.csv", csv), JsValue::UNDEFINED, None)
        .map_err(message)
        .expect("the binding analyses the example");
    let from_js: AnalysisResult =
        serde_wasm_bindgen::from_value(handle.result().map_err(message).unwrap())
            .expect("the JS object reads back as an AnalysisResult");
    assert_eq!(from_js, native.result);
    assert!(from_js
        .legs
        .left
        .as_ref()
        .is_some_and(|leg| leg.summary.speed_mps.is_some()));
}

#[wasm_bindgen_test]
fn progress_is_reported_from_zero_to_one() {
    let seen = Rc::new(RefCell::new(Vec::<f64>::new()));
    let record = {
        let seen = Rc::clone(&seen);
        Closure::<dyn FnMut(f64, String)>::new(move |fraction: f64, _stage: String| {
            seen.borrow_mut().push(fraction)
        })
    };
    let callback: js_sys::Function = record.as_ref().unchecked_ref::<js_sys::Function>().clone();
    analyze(
        two_leg("walk.csv", example_csv()),
        JsValue::UNDEFINED,
        Some(callback),
    )
    .map_err(message)
    .expect("analysis runs");
    let seen = seen.borrow();
    assert!(
        seen.len() >= 2,
        "progress was reported {} times",
        seen.len()
    );
    assert!(
        seen.windows(2).all(|pair| pair[0] <= pair[1]),
        "progress never goes back: {seen:?}"
    );
    assert!(seen.iter().all(|f| (0.0..=1.0).contains(f)));
}

#[wasm_bindgen_test]
fn traces_and_velocity_profiles_are_typed_arrays_for_every_model() {
    let handle = analyze(two_leg("walk.csv", example_csv()), JsValue::UNDEFINED, None)
        .map_err(message)
        .expect("analysis runs");
    let trace = handle.omega_trace("left").map_err(message).unwrap();
    let omega = js_sys::Reflect::get(&trace, &"omega_dps".into()).unwrap();
    let omega: js_sys::Float32Array = omega.dyn_into().expect("omega_dps is a Float32Array");
    assert!(
        omega.length() > 1000,
        "ω trace has {} samples",
        omega.length()
    );

    let result: AnalysisResult = serde_wasm_bindgen::from_value(handle.result().unwrap()).unwrap();
    let first_valid = result
        .legs
        .left
        .as_ref()
        .unwrap()
        .strides
        .iter()
        .position(|s| s.valid)
        .unwrap();
    let profiles = handle
        .velocity_profiles("left", first_valid)
        .map_err(message)
        .unwrap();
    let models: Vec<String> = profiles
        .iter()
        .map(|p| {
            js_sys::Reflect::get(&p, &"model".into())
                .unwrap()
                .as_string()
                .unwrap()
        })
        .collect();
    let expected: Vec<String> = ErrorModel::ALL
        .iter()
        .map(|m| m.name().to_string())
        .collect();
    assert_eq!(models, expected);
    for profile in profiles.iter() {
        let t: js_sys::Float64Array = js_sys::Reflect::get(&profile, &"t_s".into())
            .unwrap()
            .dyn_into()
            .unwrap();
        let vx: js_sys::Float64Array = js_sys::Reflect::get(&profile, &"vx_mps".into())
            .unwrap()
            .dyn_into()
            .unwrap();
        assert_eq!(t.length(), vx.length());
        assert!(t.length() > 10);
    }
}

#[wasm_bindgen_test]
fn defaults_are_the_command_lines() {
    let options: AnalysisOptions =
        serde_wasm_bindgen::from_value(default_options().unwrap()).unwrap();
    assert_eq!(options.model, ErrorModel::CabscsSmNumeric);
    assert_eq!(options.sensor_to_ankle_m.left, 0.25);
    assert_eq!(options.sensor_to_ankle_m.right, 0.25);
    let models: Vec<String> = serde_wasm_bindgen::from_value(error_models().unwrap()).unwrap();
    assert_eq!(models.len(), ErrorModel::ALL.len());
}

#[wasm_bindgen_test]
fn inspect_finds_both_legs_of_the_canonical_csv() {
    let layout = inspect("walk.csv", &example_csv())
        .map_err(message)
        .unwrap();
    let mapping = js_sys::Reflect::get(&layout, &"mapping".into()).unwrap();
    for leg in ["left", "right"] {
        assert!(
            js_sys::Reflect::get(&mapping, &leg.into())
                .unwrap()
                .is_object(),
            "mapping has the {leg} sensor"
        );
    }
}

#[wasm_bindgen_test]
fn bad_input_becomes_an_error_naming_the_file() {
    let broken = b"time_s,acc_x_mps2\n0.0,1.0\nnot-a-number,2.0\n".to_vec();
    let error = analyze(two_leg("broken.csv", broken), JsValue::UNDEFINED, None)
        .err()
        .map(message)
        .expect("a malformed file is an error");
    assert!(
        error.contains("broken.csv"),
        "message names the file: {error}"
    );

    let mut inputs = AnalysisInputs::new();
    let error = inputs
        .set("middle", "x.csv".into(), Vec::new())
        .err()
        .map(message)
        .unwrap();
    assert!(error.contains("two_leg, left or right"), "{error}");

    let options = js_sys::JSON::parse(r#"{"model": "no-such-model"}"#).unwrap();
    let error = analyze(two_leg("walk.csv", example_csv()), options, None)
        .err()
        .map(message)
        .unwrap();
    assert!(error.starts_with("invalid options"), "{error}");
}

#[wasm_bindgen_test]
fn an_unknown_leg_is_an_error_not_a_trap() {
    let handle = analyze(two_leg("walk.csv", example_csv()), JsValue::UNDEFINED, None)
        .map_err(message)
        .unwrap();
    let error = handle.omega_trace("middle").err().map(message).unwrap();
    assert!(error.contains("left or right"), "{error}");
    let error = handle
        .velocity_profiles("left", 100_000)
        .err()
        .map(message)
        .unwrap();
    assert!(!error.is_empty());
}

#[wasm_bindgen_test]
fn a_visit_summary_is_the_cores_and_visits_compare_in_words() {
    let handle = analyze(two_leg("walk.csv", example_csv()), JsValue::UNDEFINED, None)
        .map_err(message)
        .expect("the binding analyses the example");
    let summary = handle.visit_summary().map_err(message).expect("summarises");
    let native: AnalysisResult = serde_wasm_bindgen::from_value(handle.result().unwrap()).unwrap();
    let from_js: VisitSummary =
        serde_wasm_bindgen::from_value(summary.clone()).expect("reads back");
    assert_eq!(from_js, VisitSummary::from_result(&native).unwrap());

    let visits = js_sys::Array::new();
    for (id, date) in [("a", "2026-03-02"), ("b", "2026-03-09")] {
        let visit = js_sys::Object::new();
        js_sys::Reflect::set(&visit, &"id".into(), &id.into()).unwrap();
        js_sys::Reflect::set(&visit, &"date".into(), &date.into()).unwrap();
        js_sys::Reflect::set(&visit, &"test".into(), &"10mwt".into()).unwrap();
        js_sys::Reflect::set(&visit, &"summary".into(), &summary).unwrap();
        visits.push(&visit);
    }
    let trend = compare_visits(visits.clone().into(), "stroke")
        .map_err(message)
        .expect("compares");
    let verdict = js_sys::Reflect::get(&trend, &"since_previous".into())
        .and_then(|c| js_sys::Reflect::get(&c, &"speed".into()))
        .and_then(|s| js_sys::Reflect::get(&s, &"verdict".into()))
        .unwrap();
    assert_eq!(verdict.as_string().as_deref(), Some("no-detectable-change"));

    let error = compare_visits(visits.into(), "martians")
        .map_err(message)
        .unwrap_err();
    assert!(error.contains("known: stroke"), "{error}");
}
