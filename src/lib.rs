//! # shankgait
//!
//! Walking speed, stride length, walking inclination, gait events and gait
//! asymmetry from IMUs strapped to a person's shanks.
//!
//! The method is S. Yang's 2011 thesis (Queen's University), building on
//! Li et al., J Biomech 2010: strides are cut at the mid-stance "shank
//! vertical" event, the shank angle is integrated from the gyro, the
//! accelerations are projected to the world frame and integrated per stride,
//! and the inverted-pendulum velocity at both ends of the stride corrects the
//! drift through one of several sensor-error models.
//!
//! The pipeline, one module per step:
//!
//! | step | module |
//! |---|---|
//! | reading data (CSV, CWA, layouts, units), in chunks | [`io`] |
//! | the files of an analysis and the legs they feed | [`inputs`] |
//! | uniform resampling and gap policy | [`resample`] |
//! | zero-phase Butterworth conditioning | [`filter`] |
//! | sensor-to-shank alignment | [`alignment`] |
//! | gait events and stride segmentation | [`events`] |
//! | per-stride integration | [`stride`], in 3-D [`stride3d`] |
//! | the ankle found from the data (foot-flat lever-arm fit) | [`ankle`] |
//! | one stride's measurement and marks | [`measure`], [`activity`] |
//! | sensor-error models | [`error_models`] |
//! | trial summaries and symmetry | [`trial`] |
//! | walking bouts (free-living recordings) | [`bouts`] |
//! | real-world outcomes per day, SV95C | [`real_world`] |
//! | non-wear detection | [`wear`] |
//! | change between a patient's visits, MDC/MCID | [`longitudinal`] |
//! | agreement statistics (%RMSE, Bland–Altman) | [`stats`] |
//! | the analysis window of one leg (batch and live) | [`window`] |
//! | the analysis of any length, block by block | [`chunked`] |
//! | the whole analysis | [`pipeline`] |
//! | the live estimator | [`streaming`] |
//! | simulated walks with ground truth | [`simulator`] |
//!
//! Frames and signs follow `docs/conventions.md`: world x forward, y up;
//! shank angle θ positive when the ankle is ahead of the knee; ω = dθ/dt
//! peaks positive in mid-swing.

pub mod activity;
pub mod alignment;
pub mod ankle;
pub mod arrival_time;
pub mod bouts;
pub mod chunked;
pub mod clock;
pub mod error;
pub mod error_models;
pub mod evaluation;
pub mod events;
pub mod filter;
pub mod gap_fill;
pub mod inputs;
pub mod io;
pub mod longitudinal;
pub mod measure;
pub mod pipeline;
pub mod protocols;
pub mod real_world;
pub mod recording;
pub mod resample;
pub mod result;
pub mod simulator;
pub mod stats;
pub mod streaming;
pub mod stride;
pub mod stride3d;
pub mod trial;
pub mod walk;
pub mod wear;
pub mod window;

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::Error;
pub use recording::{ImuRecording, Leg, SagittalSignals, UniformRecording};

/// Standard gravity used throughout (conventions §1), m/s².
pub const GRAVITY_MPS2: f64 = 9.81;
