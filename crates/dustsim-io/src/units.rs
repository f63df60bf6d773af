//! Physical quantities written with units, as a user writes them in a scenario file:
//! `"300 mm"`, `"4 rpm"`, `"60 s"`, `"950 kg/m^3"`, `"70 GPa"`. A plain number is taken as SI.

use std::fmt;

/// The physical dimension a scenario value must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// m.
    Length,
    /// s.
    Time,
    /// kg.
    Mass,
    /// kg/m^3.
    Density,
    /// Pa.
    Pressure,
    /// m^3.
    Volume,
    /// m/s.
    Velocity,
    /// rad/s.
    AngularVelocity,
    /// m/s^2.
    Acceleration,
    /// rad.
    Angle,
    /// N/m.
    Stiffness,
    /// No unit.
    Dimensionless,
}

/// Units accepted per dimension, with their factor to SI.
const UNITS: &[(Dimension, &str, f64)] = &[
    (Dimension::Length, "m", 1.0),
    (Dimension::Length, "cm", 1e-2),
    (Dimension::Length, "mm", 1e-3),
    (Dimension::Length, "um", 1e-6),
    (Dimension::Length, "µm", 1e-6),
    (Dimension::Time, "s", 1.0),
    (Dimension::Time, "ms", 1e-3),
    (Dimension::Time, "us", 1e-6),
    (Dimension::Time, "µs", 1e-6),
    (Dimension::Time, "min", 60.0),
    (Dimension::Time, "h", 3600.0),
    (Dimension::Mass, "kg", 1.0),
    (Dimension::Mass, "g", 1e-3),
    (Dimension::Mass, "mg", 1e-6),
    (Dimension::Density, "kg/m^3", 1.0),
    (Dimension::Density, "kg/m3", 1.0),
    (Dimension::Density, "g/cm^3", 1e3),
    (Dimension::Density, "g/cm3", 1e3),
    (Dimension::Pressure, "Pa", 1.0),
    (Dimension::Pressure, "kPa", 1e3),
    (Dimension::Pressure, "MPa", 1e6),
    (Dimension::Pressure, "GPa", 1e9),
    (Dimension::Volume, "m^3", 1.0),
    (Dimension::Volume, "m3", 1.0),
    (Dimension::Volume, "cm^3", 1e-6),
    (Dimension::Volume, "cm3", 1e-6),
    (Dimension::Volume, "mm^3", 1e-9),
    (Dimension::Volume, "mm3", 1e-9),
    (Dimension::Volume, "L", 1e-3),
    (Dimension::Volume, "l", 1e-3),
    (Dimension::Volume, "ml", 1e-6),
    (Dimension::Volume, "mL", 1e-6),
    (Dimension::Velocity, "m/s", 1.0),
    (Dimension::Velocity, "cm/s", 1e-2),
    (Dimension::Velocity, "mm/s", 1e-3),
    (Dimension::AngularVelocity, "rad/s", 1.0),
    (
        Dimension::AngularVelocity,
        "rpm",
        std::f64::consts::TAU / 60.0,
    ),
    (
        Dimension::AngularVelocity,
        "deg/s",
        std::f64::consts::PI / 180.0,
    ),
    (Dimension::Acceleration, "m/s^2", 1.0),
    (Dimension::Acceleration, "m/s2", 1.0),
    (Dimension::Angle, "rad", 1.0),
    (Dimension::Angle, "deg", std::f64::consts::PI / 180.0),
    (Dimension::Stiffness, "N/m", 1.0),
    (Dimension::Stiffness, "kN/m", 1e3),
];

impl Dimension {
    /// The SI unit, as written in messages.
    pub fn si_unit(self) -> &'static str {
        match self {
            Dimension::Dimensionless => "(no unit)",
            _ => UNITS
                .iter()
                .find(|(d, _, f)| *d == self && *f == 1.0)
                .map_or("", |(_, u, _)| u),
        }
    }

    /// The units accepted for this dimension, comma separated.
    pub fn accepted_units(self) -> String {
        UNITS
            .iter()
            .filter(|(d, _, _)| *d == self)
            .map(|(_, u, _)| *u)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Dimension::Length => "a length",
            Dimension::Time => "a time",
            Dimension::Mass => "a mass",
            Dimension::Density => "a density",
            Dimension::Pressure => "a pressure or modulus",
            Dimension::Volume => "a volume",
            Dimension::Velocity => "a velocity",
            Dimension::AngularVelocity => "an angular velocity",
            Dimension::Acceleration => "an acceleration",
            Dimension::Angle => "an angle",
            Dimension::Stiffness => "a stiffness",
            Dimension::Dimensionless => "a plain number",
        };
        f.write_str(name)
    }
}

/// Why a quantity could not be read.
#[derive(Debug, Clone, PartialEq)]
pub enum QuantityError {
    /// The text does not start with a number.
    NotANumber,
    /// The unit is not known for the dimension.
    UnknownUnit(String),
}

/// Parses `"<number> <unit>"` (the space is optional) into an SI value of `dimension`.
pub fn parse_quantity(text: &str, dimension: Dimension) -> Result<f64, QuantityError> {
    let text = text.trim();
    let split = text
        .char_indices()
        .find(|&(k, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E') && k > 0 && is_exponent(text, k)))
        })
        .map_or(text.len(), |(k, _)| k);
    let (number, unit) = text.split_at(split);
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| QuantityError::NotANumber)?;
    let unit = unit.trim();
    if unit.is_empty() {
        return Ok(value);
    }
    UNITS
        .iter()
        .find(|(d, u, _)| *d == dimension && *u == unit)
        .map(|(_, _, factor)| value * factor)
        .ok_or_else(|| QuantityError::UnknownUnit(unit.to_string()))
}

/// Whether the 'e' at byte `k` of `text` starts an exponent (followed by a digit or a sign).
fn is_exponent(text: &str, k: usize) -> bool {
    text[k + 1..]
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_digit() || c == '-' || c == '+')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_in_common_units() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(
            parse_quantity("300 mm", Dimension::Length).unwrap(),
            0.3
        ));
        assert!(close(
            parse_quantity("4 rpm", Dimension::AngularVelocity).unwrap(),
            0.418_879_020_478_639
        ));
        assert!(close(
            parse_quantity("70 GPa", Dimension::Pressure).unwrap(),
            7e10
        ));
        assert!(close(
            parse_quantity("1e7 Pa", Dimension::Pressure).unwrap(),
            1e7
        ));
        assert!(close(
            parse_quantity("35 cm^3", Dimension::Volume).unwrap(),
            35e-6
        ));
        assert!(close(
            parse_quantity("950 kg/m^3", Dimension::Density).unwrap(),
            950.0
        ));
        assert!(close(
            parse_quantity("2.5e-3m", Dimension::Length).unwrap(),
            2.5e-3
        ));
        assert!(close(parse_quantity("60", Dimension::Time).unwrap(), 60.0));
        assert!(close(
            parse_quantity("-9.81 m/s^2", Dimension::Acceleration).unwrap(),
            -9.81
        ));
    }

    #[test]
    fn wrong_units_and_garbage_are_refused() {
        assert_eq!(
            parse_quantity("300 rpm", Dimension::Length),
            Err(QuantityError::UnknownUnit("rpm".into()))
        );
        assert_eq!(
            parse_quantity("mm", Dimension::Length),
            Err(QuantityError::NotANumber)
        );
        assert_eq!(
            parse_quantity("", Dimension::Length),
            Err(QuantityError::NotANumber)
        );
        assert!(Dimension::Length.accepted_units().contains("mm"));
    }
}
