//! Which columns of runs.arrow are factors: the one definition.

/// The components of a direction factor's unit vector: `.x .y .z` in body
/// axes, `.n .p .h` in the orbit's basis.
pub const DIRECTION_AXES: [[&str; 3]; 2] = [["x", "y", "z"], ["n", "p", "h"]];

/// A factor column of runs.arrow: a scenario key that the run's design
/// varied, written as the scenario writes it (`orbit.altitude_km`,
/// `body.inertia_kg_m2[1]`), or one component of a direction factor
/// (`initial.direction.x`, `.n .p .h` in the orbit's basis). Every factor
/// key is dotted (a key within a scenario table), and no other column is:
/// runs.arrow's own columns (`altitude_km`, `f_xx`, `moment_x`, ...) are
/// plain names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FactorId<'a>(&'a str);

impl<'a> FactorId<'a> {
    /// The factor a column holds, if it holds one.
    pub fn of_column(name: &'a str) -> Option<FactorId<'a>> {
        let (table, key) = name.split_once('.')?;
        (!table.is_empty() && !key.is_empty()).then_some(FactorId(name))
    }

    /// Whether `name` is a factor column.
    pub fn is_column(name: &str) -> bool {
        FactorId::of_column(name).is_some()
    }

    /// The column's name.
    pub fn as_str(self) -> &'a str {
        self.0
    }

    /// A direction's component: the direction's key and the component's
    /// axis (`initial.direction.x` is (`initial.direction`, `x`)).
    pub fn direction(self) -> Option<(&'a str, &'a str)> {
        let (key, axis) = self.0.rsplit_once('.')?;
        (key.ends_with(".direction") && DIRECTION_AXES.iter().any(|a| a.contains(&axis)))
            .then_some((key, axis))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factor_columns_are_the_dotted_scenario_keys() {
        for name in [
            "orbit.altitude_km",
            "body.inertia_kg_m2[1]",
            "initial.direction.h",
            "body.magnetic_tensor.scale_s_m4",
        ] {
            assert!(FactorId::is_column(name), "{name}");
        }
        for name in ["altitude_km", "f_xx", "moment_x", "group", ".x", "orbit."] {
            assert!(!FactorId::is_column(name), "{name}");
        }
        let d = FactorId::of_column("body.residual_moment.direction.y").unwrap();
        assert_eq!(d.direction(), Some(("body.residual_moment.direction", "y")));
        assert_eq!(
            FactorId::of_column("initial.direction.p").unwrap().direction(),
            Some(("initial.direction", "p"))
        );
        assert_eq!(FactorId::of_column("orbit.altitude_km").unwrap().direction(), None);
        assert_eq!(FactorId::of_column("initial.direction.q").unwrap().direction(), None);
    }
}
