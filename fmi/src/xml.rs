//! `modelDescription.xml` and `documentation/index.html`, generated with quick-xml from
//! the same variable table the binary uses. The GUID is a hash of the description's
//! content, so any change to the interface changes it, and the binary checks it at
//! `fmi2Instantiate`.

use crate::categories::LOG_CATEGORIES;
use crate::model::{Causality, Model, Var, VarType, Variability, UNITS};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;
use std::io::Cursor;

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn fmt_start(v: &Var, x: f64) -> String {
    match v.ty {
        VarType::Real => format!("{x:?}"),
        VarType::Integer => format!("{}", x as i64),
        VarType::Boolean => (if x != 0.0 { "true" } else { "false" }).to_string(),
    }
}

fn elem<'a>(name: &'a str, attrs: &[(&str, &str)]) -> BytesStart<'a> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, *v));
    }
    e
}

/// 128-bit FNV-1a (two 64-bit lanes with different offsets) as a braced UUID-like string.
fn content_hash(text: &str) -> String {
    let lane = |basis: u64| {
        let mut h = basis;
        for b in text.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01B3);
        }
        h
    };
    let (a, b) = (lane(0xcbf2_9ce4_8422_2325), lane(0x84222325_cbf29ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        (a >> 32) as u32,
        (a >> 16) as u16,
        a as u16,
        (b >> 48) as u16,
        b & 0xFFFF_FFFF_FFFF
    )
}

/// The GUID of model `M` (content hash of its description).
pub fn guid_of<M: Model>() -> String {
    content_hash(&render::<M>("{content}"))
}

/// `modelDescription.xml` of model `M`.
pub fn model_description<M: Model>() -> String {
    render::<M>(&guid_of::<M>())
}

type XmlWriter = Writer<Cursor<Vec<u8>>>;

fn ok(r: std::io::Result<()>) {
    r.expect("writing to memory")
}

/// `UnitDefinitions`: only the units the variables use, in the table's order.
fn units(w: &mut XmlWriter, vars: &[Var]) {
    ok(w.write_event(Event::Start(BytesStart::new("UnitDefinitions"))));
    for (name, [kg, m, s, rad]) in UNITS {
        if !vars.iter().any(|v| v.unit == Some(name)) {
            continue;
        }
        ok(w.write_event(Event::Start(elem("Unit", &[("name", name)]))));
        let (kg, m, s, rad) = (
            kg.to_string(),
            m.to_string(),
            s.to_string(),
            rad.to_string(),
        );
        let mut attrs = Vec::new();
        for (k, v) in [("kg", &kg), ("m", &m), ("s", &s), ("rad", &rad)] {
            if v != "0" {
                attrs.push((k, v.as_str()));
            }
        }
        ok(w.write_event(Event::Empty(elem("BaseUnit", &attrs))));
        ok(w.write_event(Event::End(BytesEnd::new("Unit"))));
    }
    ok(w.write_event(Event::End(BytesEnd::new("UnitDefinitions"))));
}

/// `ModelVariables`: one `ScalarVariable` per variable, its value reference its index.
fn variables(w: &mut XmlWriter, vars: &[Var]) {
    ok(w.write_event(Event::Start(BytesStart::new("ModelVariables"))));
    for (vr, v) in vars.iter().enumerate() {
        let vr_s = vr.to_string();
        let mut attrs = vec![
            ("name", v.name.as_str()),
            ("valueReference", vr_s.as_str()),
            ("description", v.description.as_str()),
            ("causality", causality(v.causality)),
            ("variability", variability(v.variability)),
        ];
        match v.causality {
            Causality::Parameter => attrs.push(("initial", "exact")),
            Causality::Output => attrs.push(("initial", "calculated")),
            Causality::Input => {}
        }
        ok(w.write_event(Event::Start(elem("ScalarVariable", &attrs))));
        let tag = match v.ty {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        };
        let start = v.start.map(|x| fmt_start(v, x));
        let mut ta: Vec<(&str, &str)> = Vec::new();
        if let Some(s) = &start {
            ta.push(("start", s.as_str()));
        }
        if let Some(u) = v.unit {
            ta.push(("unit", u));
        }
        let bounds = v
            .bounds
            .map(|(lo, hi)| (format!("{lo:?}"), format!("{hi:?}")));
        if let Some((lo, hi)) = &bounds {
            ta.push(("min", lo.as_str()));
            ta.push(("max", hi.as_str()));
        }
        ok(w.write_event(Event::Empty(elem(tag, &ta))));
        ok(w.write_event(Event::End(BytesEnd::new("ScalarVariable"))));
    }
    ok(w.write_event(Event::End(BytesEnd::new("ModelVariables"))));
}

/// `ModelStructure`: the outputs with their dependencies (1-based indices into
/// `ModelVariables`; a feedthrough output depends on every input) and the initial unknowns.
fn structure(w: &mut XmlWriter, vars: &[Var]) {
    let inputs: Vec<String> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Input)
        .map(|(i, _)| (i + 1).to_string())
        .collect();
    let deps_all = inputs.join(" ");
    let kinds_all = vec!["dependent"; inputs.len()].join(" ");
    ok(w.write_event(Event::Start(BytesStart::new("ModelStructure"))));
    ok(w.write_event(Event::Start(BytesStart::new("Outputs"))));
    for (i, v) in vars.iter().enumerate() {
        if v.causality != Causality::Output {
            continue;
        }
        let idx = (i + 1).to_string();
        let e = if v.feedthrough && !inputs.is_empty() {
            elem(
                "Unknown",
                &[
                    ("index", idx.as_str()),
                    ("dependencies", deps_all.as_str()),
                    ("dependenciesKind", kinds_all.as_str()),
                ],
            )
        } else {
            elem("Unknown", &[("index", idx.as_str()), ("dependencies", "")])
        };
        ok(w.write_event(Event::Empty(e)));
    }
    ok(w.write_event(Event::End(BytesEnd::new("Outputs"))));
    ok(w.write_event(Event::Start(BytesStart::new("InitialUnknowns"))));
    for (i, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            let idx = (i + 1).to_string();
            ok(w.write_event(Event::Empty(elem("Unknown", &[("index", idx.as_str())]))));
        }
    }
    ok(w.write_event(Event::End(BytesEnd::new("InitialUnknowns"))));
    ok(w.write_event(Event::End(BytesEnd::new("ModelStructure"))));
}

fn render<M: Model>(guid: &str) -> String {
    let vars = M::variables();
    let mut w = Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 2);
    ok(w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))));
    let n_events = "0";
    ok(w.write_event(Event::Start(elem(
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0"),
            ("modelName", M::IDENTIFIER),
            ("guid", guid),
            ("description", M::DESCRIPTION),
            (
                "generationTool",
                concat!("bicopter fmu ", env!("CARGO_PKG_VERSION")),
            ),
            ("variableNamingConvention", "structured"),
            ("numberOfEventIndicators", n_events),
        ],
    ))));
    ok(w.write_event(Event::Empty(elem(
        "CoSimulation",
        &[
            ("modelIdentifier", M::IDENTIFIER),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "false"),
            ("maxOutputDerivativeOrder", "0"),
            ("canRunAsynchronuously", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "false"),
        ],
    ))));
    units(&mut w, vars);
    ok(w.write_event(Event::Start(BytesStart::new("LogCategories"))));
    for (name, d) in LOG_CATEGORIES {
        ok(w.write_event(Event::Empty(elem(
            "Category",
            &[("name", name), ("description", d)],
        ))));
    }
    ok(w.write_event(Event::End(BytesEnd::new("LogCategories"))));
    let (start, stop, step) = (
        M::DEFAULT_START.to_string(),
        format!("{:?}", M::DEFAULT_STOP),
        format!("{:?}", M::DEFAULT_STEP),
    );
    ok(w.write_event(Event::Empty(elem(
        "DefaultExperiment",
        &[
            ("startTime", start.as_str()),
            ("stopTime", stop.as_str()),
            ("stepSize", step.as_str()),
        ],
    ))));

    variables(&mut w, vars);
    structure(&mut w, vars);
    ok(w.write_event(Event::End(BytesEnd::new("fmiModelDescription"))));
    let mut s = String::from_utf8(w.into_inner().into_inner()).expect("UTF-8");
    s.push('\n');
    s
}

/// `documentation/index.html`: the model's notes and a table of every variable.
pub fn documentation<M: Model>() -> String {
    let mut w = Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 1);
    let ok = |r: std::io::Result<()>| r.expect("writing to memory");
    let text = |w: &mut Writer<Cursor<Vec<u8>>>, tag: &str, t: &str| {
        ok(w.write_event(Event::Start(BytesStart::new(tag))));
        ok(w.write_event(Event::Text(BytesText::new(t))));
        ok(w.write_event(Event::End(BytesEnd::new(tag))));
    };
    ok(w.write_event(Event::Start(BytesStart::new("html"))));
    ok(w.write_event(Event::Start(BytesStart::new("head"))));
    ok(w.write_event(Event::Empty(elem("meta", &[("charset", "utf-8")]))));
    text(&mut w, "title", M::IDENTIFIER);
    text(&mut w, "style", "body{font-family:sans-serif;max-width:70em;margin:2em auto}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}");
    ok(w.write_event(Event::End(BytesEnd::new("head"))));
    ok(w.write_event(Event::Start(BytesStart::new("body"))));
    text(&mut w, "h1", M::IDENTIFIER);
    text(&mut w, "p", M::DESCRIPTION);
    for para in M::NOTES.split("\n\n") {
        text(&mut w, "p", para.trim());
    }
    text(&mut w, "p", &format!("GUID {}", guid_of::<M>()));
    ok(w.write_event(Event::Start(BytesStart::new("table"))));
    ok(w.write_event(Event::Start(BytesStart::new("tr"))));
    for h in [
        "vr",
        "name",
        "type",
        "causality",
        "variability",
        "start",
        "unit",
        "description",
    ] {
        text(&mut w, "th", h);
    }
    ok(w.write_event(Event::End(BytesEnd::new("tr"))));
    for (vr, v) in M::variables().iter().enumerate() {
        ok(w.write_event(Event::Start(BytesStart::new("tr"))));
        let ty = match v.ty {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        };
        let start = v.start.map(|x| fmt_start(v, x)).unwrap_or_default();
        for cell in [
            vr.to_string().as_str(),
            &v.name,
            ty,
            causality(v.causality),
            variability(v.variability),
            &start,
            v.unit.unwrap_or(""),
            &v.description,
        ] {
            text(&mut w, "td", cell);
        }
        ok(w.write_event(Event::End(BytesEnd::new("tr"))));
    }
    ok(w.write_event(Event::End(BytesEnd::new("table"))));
    ok(w.write_event(Event::End(BytesEnd::new("body"))));
    ok(w.write_event(Event::End(BytesEnd::new("html"))));
    let mut s = String::from("<!DOCTYPE html>\n");
    s.push_str(&String::from_utf8(w.into_inner().into_inner()).expect("UTF-8"));
    s.push('\n');
    s
}
