//! [`SweepSpec`]: which parameter a figure varies, over which values.

use serde::{Deserialize, Serialize};

use crate::config::DataSize;
use crate::error::{FieldError, FieldErrors};
use crate::{ScenarioConfig, ScenarioError};

/// A scenario parameter a sweep can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum SweepParameter {
    /// `ris.elements` (`M`), an integer.
    #[serde(rename = "ris.elements")]
    RisElements,
    /// `devices.count` (`I`), an integer.
    #[serde(rename = "devices.count")]
    DeviceCount,
    /// `devices.data_bits` (`Z`, fixed for every device), bits.
    #[serde(rename = "devices.data_bits")]
    DataBits,
    /// `fleet.uavs` (`U`), an integer; the UAVs start at the default spread
    /// ([`ScenarioConfig::uav_starts`]) unless the base gives starts.
    #[serde(rename = "fleet.uavs")]
    FleetUavs,
    /// `fleet.min_separation_m` (`d_min`), metres.
    #[serde(rename = "fleet.min_separation_m")]
    MinSeparation,
}

impl SweepParameter {
    /// The dotted config path this parameter sets.
    pub fn path(self) -> &'static str {
        match self {
            SweepParameter::RisElements => "ris.elements",
            SweepParameter::DeviceCount => "devices.count",
            SweepParameter::DataBits => "devices.data_bits",
            SweepParameter::FleetUavs => "fleet.uavs",
            SweepParameter::MinSeparation => "fleet.min_separation_m",
        }
    }
}

/// A one-parameter sweep over a base scenario (the x axis of Figs. 5-8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// What the sweep shows, in words.
    pub description: String,
    /// The scenario preset the points start from.
    pub base: String,
    /// The parameter that varies.
    pub parameter: SweepParameter,
    /// Its values, in plotting order.
    pub values: Vec<f64>,
    /// Parameters set on the base before the swept one, in order (a sweep
    /// of `U` without the RIS sets `ris.elements = 0`). Absent from files
    /// when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<SweepSetting>,
}

/// One parameter of a [`SweepSpec::set`]: the value it has at every point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSetting {
    /// The parameter.
    pub parameter: SweepParameter,
    /// Its value.
    pub value: f64,
}

impl SweepSpec {
    /// `base` with the swept parameter set to `value`, validated. Integer
    /// parameters reject non-integral values rather than rounding them.
    ///
    /// The settings of [`set`](Self::set) come first, then the swept
    /// parameter.
    pub fn apply(
        &self,
        base: &ScenarioConfig,
        value: f64,
    ) -> Result<ScenarioConfig, ScenarioError> {
        let mut c = base.clone();
        for s in &self.set {
            set(&mut c, s.parameter, s.value)?;
        }
        set(&mut c, self.parameter, value)?;
        c.validate()?;
        Ok(c)
    }

    /// The base preset with the [`set`](Self::set) parameters, validated:
    /// what every point starts from.
    pub fn base_config(&self) -> Result<ScenarioConfig, ScenarioError> {
        let mut c = ScenarioConfig::preset(&self.base)?;
        for s in &self.set {
            set(&mut c, s.parameter, s.value)?;
        }
        c.validate()?;
        Ok(c)
    }

    /// Every point `(value, config)` of the sweep over its base preset, validated.
    pub fn points(&self) -> Result<Vec<(f64, ScenarioConfig)>, ScenarioError> {
        if self.values.is_empty() {
            return Err(ScenarioError::Invalid(FieldErrors(vec![FieldError::new(
                "values",
                "[]",
                "at least one value",
            )])));
        }
        for (k, v) in self.values.iter().enumerate() {
            if self.values[..k].contains(v) {
                return Err(ScenarioError::Invalid(FieldErrors(vec![FieldError::new(
                    "values",
                    v,
                    "each value once",
                )])));
            }
        }
        let base = ScenarioConfig::preset(&self.base)?;
        self.values
            .iter()
            .map(|&v| Ok((v, self.apply(&base, v)?)))
            .collect()
    }
}

/// Sets `parameter` of `c` to `value`; integer parameters reject
/// non-integral values rather than rounding them (the config is validated
/// by the caller).
fn set(c: &mut ScenarioConfig, parameter: SweepParameter, value: f64) -> Result<(), ScenarioError> {
    let integer = || -> Result<u32, ScenarioError> {
        if value.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&value) {
            Ok(value as u32)
        } else {
            Err(ScenarioError::Invalid(FieldErrors(vec![FieldError::new(
                parameter.path(),
                value,
                "a non-negative integer",
            )])))
        }
    };
    match parameter {
        SweepParameter::RisElements => c.ris.elements = integer()?,
        SweepParameter::DeviceCount => c.devices.count = integer()?,
        SweepParameter::DataBits => c.devices.data_bits = DataSize::Fixed(value),
        SweepParameter::FleetUavs => c.fleet.uavs = integer()?,
        SweepParameter::MinSeparation => c.fleet.min_separation_m = value,
    }
    Ok(())
}
