//! `unit_convert`: converts a value from one unit to another of the same dimension.
//!
//! Calls: `output` reads `u` (feedthrough) and writes `y = a u + b`, where `a` and
//! `b` follow from the two units' factors and offsets ([`shipland_framework::unit`]);
//! there is no state.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, Vec3};
use shipland_framework::registry::Kind;
use shipland_framework::unit::{Relation, Unit};

/// What the block converts: one number or a 3-vector (each component alike).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default, schemars::JsonSchema)]
pub enum Shape {
    #[default]
    Scalar,
    Vec3,
}

/// Parameters of [`UnitConvert`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct UnitConvertParams {
    /// The unit of `u`, e.g. `"ft"`.
    pub from: String,
    /// The unit of `y`, of the same dimension as `from`, e.g. `"m"`.
    pub to: String,
    /// `Scalar` (an `f64`) or `Vec3`. Default `Scalar`.
    pub shape: Shape,
}

impl Default for UnitConvertParams {
    fn default() -> Self {
        UnitConvertParams {
            from: "1".into(),
            to: "1".into(),
            shape: Shape::Scalar,
        }
    }
}

enum Ports {
    Scalar(InputPort<f64>, OutputPort<f64>),
    Vec3(InputPort<Vec3>, OutputPort<Vec3>),
}

/// Kind `unit_convert`: `y = a · u + b`, from unit `from` to unit `to`.
///
/// `a` and `b` are exact consequences of the units' definitions: with `x_SI = f x +
/// o` for each, `a = f_from / f_to` and `b = (o_from − o_to) / f_to` (ft → m: `a =
/// 0.3048`; degC → K: `b = 273.15`). Units of different dimensions are refused.
///
/// | port    | type            | unit   | rate             | feedthrough |
/// |---------|-----------------|--------|------------------|-------------|
/// | in `u`  | `f64` or `Vec3` | `from` | the block's rate | → `y`       |
/// | out `y` | `f64` or `Vec3` | `to`   | the block's rate | from `u`    |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "unit_convert", r#"(from: "ft", to: "m")"#, 100.0)?;
/// h.set_input("u", Value::F64(100.0))?;
/// h.step()?;
/// assert_eq!(h.f64("y")?, 30.48);
/// # Ok::<(), String>(())
/// ```
pub struct UnitConvert {
    a: f64,
    b: f64,
    ports: Ports,
}

impl Kind for UnitConvert {
    const NAME: &'static str = "unit_convert";
    const SUMMARY: &'static str = "Converts between units of one dimension: y = a u + b";
    type Params = UnitConvertParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<UnitConvertParams>()
    }

    fn build(p: UnitConvertParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let from = Unit::parse(&p.from).map_err(|e| format!("from: {e}"))?;
        let to = Unit::parse(&p.to).map_err(|e| format!("to: {e}"))?;
        if from.variable().is_some() || to.variable().is_some() {
            return Err("from and to must be units, not `$` variables".into());
        }
        let (a, off) = match from.relation_to(&to) {
            Relation::Same => (1.0, 0.0),
            Relation::Convertible { factor, offset } => (factor, offset),
            Relation::Incompatible => {
                return Err(format!(
                    "cannot convert {} to {}: {}",
                    p.from,
                    p.to,
                    from.mismatch(&to).unwrap_or_default()
                ));
            }
        };
        let ports = match p.shape {
            Shape::Scalar => {
                let u = b.input::<f64>("u", &p.from, "the value in `from`");
                let y = b.output::<f64>("y", &p.to, "the value in `to`");
                b.feedthrough(u, y);
                Ports::Scalar(u, y)
            }
            Shape::Vec3 => {
                let u = b.input::<Vec3>("u", &p.from, "the vector in `from`");
                let y = b.output::<Vec3>("y", &p.to, "the vector in `to`");
                b.feedthrough(u, y);
                Ports::Vec3(u, y)
            }
        };
        Ok(Box::new(UnitConvert { a, b: off, ports }))
    }
}

impl Component for UnitConvert {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        match self.ports {
            Ports::Scalar(u, y) => {
                let v = self.a * ctx.input(u) + self.b;
                ctx.set(y, v);
            }
            Ports::Vec3(u, y) => {
                let v = ctx.input(u).map(|x| self.a * x + self.b);
                ctx.set(y, v);
            }
        }
        Ok(())
    }

    // Stateless: the output is a function of the input alone.
    shipland_framework::stateless!();
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Value;

    fn convert(params: &str, u: Value) -> Value {
        let mut h = Harness::new(&crate::registry(), "unit_convert", params, 10.0).unwrap();
        h.set_input("u", u).unwrap();
        h.step().unwrap();
        h.output("y").unwrap().clone()
    }

    #[test]
    fn converts_by_factor_and_offset() {
        // 3600 kn is 1852 m/s, up to the rounding of 1852/3600.
        let Value::F64(y) = convert(r#"(from: "kn", to: "m/s")"#, Value::F64(3600.0)) else {
            panic!()
        };
        assert!((y - 1852.0).abs() < 1e-12, "{y}");
        assert_eq!(
            convert(r#"(from: "degC", to: "K")"#, Value::F64(15.0)),
            Value::F64(288.15)
        );
        assert_eq!(
            convert(
                r#"(from: "ft", to: "m", shape: Vec3)"#,
                Value::Vec3([1.0, 10.0, -100.0])
            ),
            Value::Vec3([0.3048, 3.048, -30.48])
        );
        assert_eq!(
            convert(r#"(from: "m.s-1", to: "m/s")"#, Value::F64(2.5)),
            Value::F64(2.5)
        );
    }

    #[test]
    fn refuses_another_dimension_or_an_unknown_unit() {
        let err = |p: &str| Harness::new(&crate::registry(), "unit_convert", p, 10.0).err().unwrap();
        assert_eq!(
            err(r#"(from: "m", to: "s")"#),
            "cannot convert m to s: m is a length (m) and s is a time (s): they cannot be connected; fix the unit of one side"
        );
        assert_eq!(
            err(r#"(from: "meters", to: "m")"#),
            "from: unknown unit symbol `meters` in `meters`; write `m`"
        );
    }
}
