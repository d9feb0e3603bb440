//! The serde types of a model file, as TOML gives it (strings for expressions,
//! spans kept), before validation.

use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawModel {
    pub(crate) name: Spanned<String>,
    pub(crate) title: Option<String>,
    pub(crate) notes: Option<String>,
    pub(crate) coordinates: RawCoordinates,
    pub(crate) parameters: OrderedMap<Spanned<RawParameter>>,
    pub(crate) field: Option<RawField>,
    pub(crate) dynamics: Spanned<RawDynamics>,
    pub(crate) chain: Option<Spanned<RawChain>>,
    #[serde(default)]
    pub(crate) body: Vec<Spanned<RawBody>>,
    pub(crate) emit: Option<RawEmit>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEmit {
    /// `"libm"` (the default) or `"inline"`.
    pub(crate) trig: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCoordinates {
    pub(crate) generalized: Spanned<Vec<Spanned<String>>>,
    #[serde(default)]
    pub(crate) prescribed: Vec<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawParameter {
    pub(crate) value: Spanned<f64>,
    pub(crate) unit: String,
    pub(crate) description: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawField {
    pub(crate) components: Spanned<Vec<Spanned<String>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDynamics {
    pub(crate) inputs: Spanned<Vec<Spanned<String>>>,
    pub(crate) velocity_basis: Option<Spanned<Vec<Spanned<String>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawChain {
    pub(crate) base_angle: Option<Spanned<String>>,
    // Defaulted so that a chain without links gets the "chain is empty" message.
    #[serde(default)]
    pub(crate) link: Vec<Spanned<RawLink>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLink {
    pub(crate) name: Option<String>,
    pub(crate) joint: Spanned<String>,
    pub(crate) mass: Spanned<String>,
    pub(crate) inertia: Spanned<String>,
    pub(crate) length: Option<Spanned<String>>,
    pub(crate) com: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBody {
    pub(crate) name: String,
    pub(crate) mass: Spanned<String>,
    pub(crate) inertia: Spanned<String>,
    pub(crate) angle: Spanned<String>,
    pub(crate) position: Spanned<Vec<Spanned<String>>>,
}

/// A TOML table read in document order (serde maps would sort it), so that
/// parameters keep the order the model file gives them.
pub(crate) struct OrderedMap<V>(pub(crate) Vec<(Spanned<String>, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for OrderedMap<V> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor<V>(std::marker::PhantomData<V>);
        impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Visitor<V> {
            type Value = OrderedMap<V>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<OrderedMap<V>, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry()? {
                    entries.push(entry);
                }
                Ok(OrderedMap(entries))
            }
        }
        d.deserialize_map(Visitor(std::marker::PhantomData))
    }
}
