//! `NullController`: the controller's variable table with no computation at all. It is
//! the per-call overhead floor that `scripts/bench_fmu.py` compares the real controller with.

use crate::model::{Model, Var};
use crate::models::controller::BicopterController;

/// A model that does nothing.
#[derive(Clone, Debug)]
pub struct NullController;

impl Model for NullController {
    const IDENTIFIER: &'static str = "NullController";
    const DESCRIPTION: &'static str =
        "Benchmark baseline: the BicopterController interface, computing nothing";
    const NOTES: &'static str = "For benchmarks only.";

    fn variables() -> &'static [Var] {
        BicopterController::variables()
    }
    fn new() -> Self {
        NullController
    }
    fn initialize(&mut self, _t0: f64, _v: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
    fn calculate(&mut self, _t: f64, _v: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _t: f64, _h: f64, _v: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
    fn save(&self, _out: &mut Vec<f64>) {}
    fn load(&mut self, _values: &[f64], _data: &[f64]) -> Result<(), String> {
        Ok(())
    }
}
