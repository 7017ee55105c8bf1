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
}

impl SweepParameter {
    /// The dotted config path this parameter sets.
    pub fn path(self) -> &'static str {
        match self {
            SweepParameter::RisElements => "ris.elements",
            SweepParameter::DeviceCount => "devices.count",
            SweepParameter::DataBits => "devices.data_bits",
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
}

impl SweepSpec {
    /// `base` with the swept parameter set to `value`, validated. Integer
    /// parameters reject non-integral values rather than rounding them.
    pub fn apply(
        &self,
        base: &ScenarioConfig,
        value: f64,
    ) -> Result<ScenarioConfig, ScenarioError> {
        let mut c = base.clone();
        let integer = || -> Result<u32, ScenarioError> {
            if value.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&value) {
                Ok(value as u32)
            } else {
                Err(ScenarioError::Invalid(FieldErrors(vec![FieldError::new(
                    self.parameter.path(),
                    value,
                    "a non-negative integer",
                )])))
            }
        };
        match self.parameter {
            SweepParameter::RisElements => c.ris.elements = integer()?,
            SweepParameter::DeviceCount => c.devices.count = integer()?,
            SweepParameter::DataBits => c.devices.data_bits = DataSize::Fixed(value),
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
