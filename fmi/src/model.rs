//! What a model provides to the FMI layer: its variable table and four behaviours.
//!
//! The variable table is the single source of truth: the binary reads and writes values
//! through it, and `modelDescription.xml` is generated from it (see [`crate::xml`]).
//! Value references are the positions in the table.

/// FMI 2.0 base types used here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
}

/// FMI 2.0 causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the environment before initialisation (or between steps if tunable).
    Parameter,
    /// Set by the environment at communication points.
    Input,
    /// Computed by the FMU.
    Output,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialisation.
    Fixed,
    /// May change between steps.
    Tunable,
    /// Changes only at communication points.
    Discrete,
    /// Real signal.
    Continuous,
}

/// One model variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    /// Structured name, e.g. `R[1,2]`.
    pub name: String,
    /// Base type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Start value (parameters and inputs); outputs are `initial="calculated"` without one.
    pub start: Option<f64>,
    /// Unit name from [`UNITS`], if any.
    pub unit: Option<&'static str>,
    /// One-line description.
    pub description: String,
    /// For outputs: whether the value depends directly on inputs (feedthrough).
    pub feedthrough: bool,
    /// Real parameters of a schema: the `min` and `max` attributes (the model's own check
    /// may also exclude an end).
    pub bounds: Option<(f64, f64)>,
}

/// The units used by the models: `(name, kg, m, s, rad)` exponents.
pub const UNITS: [(&str, [i32; 4]); 19] = [
    ("kg", [1, 0, 0, 0]),
    ("m", [0, 1, 0, 0]),
    ("s", [0, 0, 1, 0]),
    ("rad", [0, 0, 0, 1]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("m/s3", [0, 1, -3, 0]),
    ("m/s4", [0, 1, -4, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("rad/s2", [0, 0, -2, 1]),
    ("N", [1, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("kg.m2", [1, 2, 0, 0]),
    ("W", [1, 2, -3, 0]),
    ("1/s2", [0, 0, -2, 0]),
    ("1/s", [0, 0, -1, 0]),
    ("1/s3", [0, 0, -3, 0]),
    ("m.s", [0, 1, 1, 0]),
    ("Hz", [0, 0, -1, 0]),
];

/// Shorthand builders for the model files.
impl Var {
    fn new(
        name: impl Into<String>,
        ty: VarType,
        c: Causality,
        v: Variability,
        start: Option<f64>,
        unit: Option<&'static str>,
        d: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            ty,
            causality: c,
            variability: v,
            start,
            unit,
            description: d.into(),
            feedthrough: false,
            bounds: None,
        }
    }
    /// A fixed Real parameter.
    pub fn param(
        name: impl Into<String>,
        start: f64,
        unit: Option<&'static str>,
        d: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            VarType::Real,
            Causality::Parameter,
            Variability::Fixed,
            Some(start),
            unit,
            d,
        )
    }
    /// A tunable Real parameter.
    pub fn tunable(
        name: impl Into<String>,
        start: f64,
        unit: Option<&'static str>,
        d: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            VarType::Real,
            Causality::Parameter,
            Variability::Tunable,
            Some(start),
            unit,
            d,
        )
    }
    /// A fixed Integer parameter.
    pub fn int_param(name: impl Into<String>, start: i32, d: impl Into<String>) -> Self {
        Self::new(
            name,
            VarType::Integer,
            Causality::Parameter,
            Variability::Fixed,
            Some(start as f64),
            None,
            d,
        )
    }
    /// A fixed Boolean parameter.
    pub fn bool_param(name: impl Into<String>, start: bool, d: impl Into<String>) -> Self {
        Self::new(
            name,
            VarType::Boolean,
            Causality::Parameter,
            Variability::Fixed,
            Some(start as u8 as f64),
            None,
            d,
        )
    }
    /// A continuous Real input.
    pub fn input(
        name: impl Into<String>,
        start: f64,
        unit: Option<&'static str>,
        d: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            VarType::Real,
            Causality::Input,
            Variability::Continuous,
            Some(start),
            unit,
            d,
        )
    }
    /// A discrete Integer input.
    pub fn int_input(name: impl Into<String>, start: i32, d: impl Into<String>) -> Self {
        Self::new(
            name,
            VarType::Integer,
            Causality::Input,
            Variability::Discrete,
            Some(start as f64),
            None,
            d,
        )
    }
    /// A discrete Boolean input.
    pub fn bool_input(name: impl Into<String>, start: bool, d: impl Into<String>) -> Self {
        Self::new(
            name,
            VarType::Boolean,
            Causality::Input,
            Variability::Discrete,
            Some(start as u8 as f64),
            None,
            d,
        )
    }
    /// A continuous Real output; `feedthrough` when it depends directly on inputs.
    pub fn output(
        name: impl Into<String>,
        unit: Option<&'static str>,
        feedthrough: bool,
        d: impl Into<String>,
    ) -> Self {
        let mut v = Self::new(
            name,
            VarType::Real,
            Causality::Output,
            Variability::Continuous,
            None,
            unit,
            d,
        );
        v.feedthrough = feedthrough;
        v
    }
    /// A discrete Integer output.
    pub fn int_output(name: impl Into<String>, feedthrough: bool, d: impl Into<String>) -> Self {
        let mut v = Self::new(
            name,
            VarType::Integer,
            Causality::Output,
            Variability::Discrete,
            None,
            None,
            d,
        );
        v.feedthrough = feedthrough;
        v
    }
    /// A discrete Boolean output.
    pub fn bool_output(name: impl Into<String>, feedthrough: bool, d: impl Into<String>) -> Self {
        let mut v = Self::new(
            name,
            VarType::Boolean,
            Causality::Output,
            Variability::Discrete,
            None,
            None,
            d,
        );
        v.feedthrough = feedthrough;
        v
    }
}

/// Adds `base[1]..base[3]` with descriptions `desc (axis i)`.
pub fn vec3(out: &mut Vec<Var>, base: &str, mk: impl Fn(String, String) -> Var, desc: &str) {
    for i in 1..=3 {
        out.push(mk(format!("{base}[{i}]"), format!("{desc}, component {i}")));
    }
}

/// Adds `base[i,j]` for i, j = 1..3 (row-major), descriptions `desc, row i column j`.
pub fn mat3(out: &mut Vec<Var>, base: &str, mk: impl Fn(String, String) -> Var, desc: &str) {
    for i in 1..=3 {
        for j in 1..=3 {
            out.push(mk(
                format!("{base}[{i},{j}]"),
                format!("{desc}, row {i} column {j}"),
            ));
        }
    }
}

/// The model-specific part of an FMU.
pub trait Model: Clone + Send + 'static {
    /// `modelIdentifier` and `modelName`.
    const IDENTIFIER: &'static str;
    /// One-line description for the XML and the documentation.
    const DESCRIPTION: &'static str;
    /// Longer notes for `documentation/index.html` (paragraphs separated by blank lines).
    const NOTES: &'static str;
    /// `DefaultExperiment` start time (s).
    const DEFAULT_START: f64 = 0.0;
    /// `DefaultExperiment` stop time (s).
    const DEFAULT_STOP: f64 = 60.0;
    /// `DefaultExperiment` step size (s).
    const DEFAULT_STEP: f64 = 0.02;

    /// The variable table (value reference = index).
    fn variables() -> &'static [Var];

    /// A model in its start state.
    fn new() -> Self;

    /// Validates parameters and initialises internal state at the end of initialisation.
    fn initialize(&mut self, t0: f64, v: &mut [f64]) -> Result<(), String>;

    /// Recomputes outputs from the values at communication point `t` (called when outputs
    /// are read after inputs changed, after initialisation and after each step).
    fn calculate(&mut self, t: f64, v: &mut [f64]) -> Result<(), String>;

    /// Advances internal state from `t` to `t + h`.
    fn do_step(&mut self, t: f64, h: f64, v: &mut [f64]) -> Result<(), String>;

    /// Internal state (beyond the variable values) as numbers.
    fn save(&self, out: &mut Vec<f64>);

    /// Restores what [`Model::save`] wrote; `values` are the restored variable values
    /// (parameters included), from which the model may rebuild its configuration.
    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String>;

    /// Why this instance's state cannot be serialised (`fmi2SerializedFMUstateSize` and
    /// `fmi2SerializeFMUstate` log it and return `fmi2Error`), or `None` (the default): a
    /// model whose state holds a part without a complete numeric form refuses here, while
    /// `fmi2GetFMUstate` and `fmi2SetFMUstate`, which copy the instance, still work.
    fn serialization_refused(&self) -> Option<String> {
        None
    }

    /// Checks a deserialised state before it is accepted (`fmi2DeSerializeFMUstate`):
    /// `values` are the variable values, `data` what [`Model::save`] wrote. The layer has
    /// already checked the header, the lengths, and that Integer and Boolean values are
    /// integers (Booleans 0 or 1).
    ///
    /// The default accepts only finite variable values, and model data that is finite or
    /// NaN (the models' "not yet" marker, e.g. no evaluation so far); an infinity is
    /// refused. A model whose data holds more structure (a rotation, raw bit patterns, a
    /// flag) overrides this with the exact checks.
    fn validate_state(values: &[f64], data: &[f64]) -> Result<(), String> {
        let vars = Self::variables();
        for (v, x) in vars.iter().zip(values) {
            if !x.is_finite() {
                return Err(format!("state: variable `{}` = {x} is not finite", v.name));
            }
        }
        if let Some((i, x)) = data.iter().enumerate().find(|(_, x)| x.is_infinite()) {
            return Err(format!("state: model data [{i}] = {x} is not finite"));
        }
        Ok(())
    }
}

/// Builds a variable table and remembers where each group starts.
#[derive(Default)]
pub struct Table {
    /// The variables so far.
    pub vars: Vec<Var>,
}

impl Table {
    /// Adds one variable; returns its value reference.
    pub fn add(&mut self, v: Var) -> usize {
        self.vars.push(v);
        self.vars.len() - 1
    }
    /// Adds `base[1..3]`; returns the first value reference.
    pub fn add3(&mut self, base: &str, mk: impl Fn(String, String) -> Var, desc: &str) -> usize {
        let first = self.vars.len();
        vec3(&mut self.vars, base, mk, desc);
        first
    }
    /// Adds fixed Real parameters `base[1..3]` with start values `start`.
    pub fn add3_start(
        &mut self,
        base: &str,
        start: [f64; 3],
        unit: Option<&'static str>,
        desc: &str,
    ) -> usize {
        let first = self.add3(base, |n, d| Var::param(n, 0.0, unit, d), desc);
        for (i, x) in start.iter().enumerate() {
            self.vars[first + i].start = Some(*x);
        }
        first
    }

    /// Adds `base[i,j]`, row-major; returns the first value reference.
    pub fn add9(&mut self, base: &str, mk: impl Fn(String, String) -> Var, desc: &str) -> usize {
        let first = self.vars.len();
        mat3(&mut self.vars, base, mk, desc);
        first
    }
}

/// The position of each of `M`'s variables in its value vector, by name (for tests and
/// tools that address variables by name, as a master does).
pub fn index_by_name<M: Model>() -> std::collections::HashMap<String, usize> {
    M::variables()
        .iter()
        .enumerate()
        .map(|(i, v)| (v.name.clone(), i))
        .collect()
}

/// `M`'s value vector at the start values (outputs, which have none, at 0).
pub fn start_values<M: Model>() -> Vec<f64> {
    M::variables()
        .iter()
        .map(|x| x.start.unwrap_or(0.0))
        .collect()
}
