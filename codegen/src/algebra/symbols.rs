//! The symbol table: every name an expression may use, and what kind of quantity it is.

use std::collections::HashMap;
use std::fmt;

/// A symbol's index in its [`Symbols`] table. The order of ids is the order of
/// monomials and angles in the normal form, so it is chosen to read well:
/// parameters, then coordinates, velocities, accelerations, field components.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Default)]
pub struct SymId(pub u32);

impl SymId {
    /// The index as a `usize`, for vectors of values.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Whether a coordinate's force is an output (`q`) or its motion an input (`r`).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Role {
    /// Generalized: `tau` has one entry per such coordinate.
    Generalized,
    /// Prescribed: value, velocity and acceleration are given (the base angle `th0`).
    Prescribed,
}

/// What a symbol stands for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SymbolKind {
    /// A constant physical parameter (`m1`, `l2`).
    Parameter,
    /// A coordinate (`th1`).
    Coordinate(Role),
    /// The time derivative of a coordinate (`th1_dot`).
    Velocity(SymId),
    /// The second time derivative of a coordinate (`th1_ddot`).
    Acceleration(SymId),
    /// A component of the uniform acceleration field (`a1`, `a2`).
    Field,
    /// A name that is not part of the model, e.g. a symbol read from a published
    /// equation that the model does not declare; treated as a constant.
    Free,
    /// `1 / Σ m`, the reciprocal of the whole robot's mass: a parameter derived
    /// from the others, so that the centre of mass is a polynomial.
    InverseMass,
}

/// One entry of the table.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Symbol {
    /// The name used in model files and generated code.
    pub name: String,
    /// What it stands for.
    pub kind: SymbolKind,
}

/// How a symbol changes in time, for the total time derivative.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Rate {
    /// It is constant.
    Zero,
    /// Its derivative is this symbol.
    Symbol(SymId),
    /// Its derivative is not a symbol of the model (the derivative of an acceleration).
    Unknown,
}

/// Velocity symbols are named `<coordinate>_dot`, accelerations `<coordinate>_ddot`.
pub const VELOCITY_SUFFIX: &str = "_dot";
/// See [`VELOCITY_SUFFIX`].
pub const ACCELERATION_SUFFIX: &str = "_ddot";

/// All symbols of a model, by id and by name.
#[derive(Clone, Default, Debug)]
pub struct Symbols {
    list: Vec<Symbol>,
    by_name: HashMap<String, SymId>,
}

impl Symbols {
    /// An empty table.
    pub fn new() -> Symbols {
        Symbols::default()
    }

    /// Adds a symbol; `None` if the name is taken.
    pub fn add(&mut self, name: &str, kind: SymbolKind) -> Option<SymId> {
        if self.by_name.contains_key(name) {
            return None;
        }
        let id = SymId(u32::try_from(self.list.len()).expect("fewer than 2^32 symbols"));
        self.list.push(Symbol {
            name: name.to_string(),
            kind,
        });
        self.by_name.insert(name.to_string(), id);
        Some(id)
    }

    /// Adds a coordinate with its velocity and acceleration; `Err(name)` names the
    /// first of the three names that is taken.
    pub fn add_coordinate(&mut self, name: &str, role: Role) -> Result<SymId, String> {
        let vel = format!("{name}{VELOCITY_SUFFIX}");
        let acc = format!("{name}{ACCELERATION_SUFFIX}");
        for n in [name, &vel, &acc] {
            if self.by_name.contains_key(n) {
                return Err(n.to_string());
            }
        }
        let q = self
            .add(name, SymbolKind::Coordinate(role))
            .expect("checked");
        self.add(&vel, SymbolKind::Velocity(q)).expect("checked");
        self.add(&acc, SymbolKind::Acceleration(q))
            .expect("checked");
        Ok(q)
    }

    /// The id of a name.
    pub fn lookup(&self, name: &str) -> Option<SymId> {
        self.by_name.get(name).copied()
    }

    /// The symbol with an id.
    pub fn get(&self, id: SymId) -> &Symbol {
        &self.list[id.index()]
    }

    /// The name of an id.
    pub fn name(&self, id: SymId) -> &str {
        &self.list[id.index()].name
    }

    /// How many symbols there are.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// All ids with their symbols, in id order.
    pub fn iter(&self) -> impl Iterator<Item = (SymId, &Symbol)> {
        self.list
            .iter()
            .enumerate()
            .map(|(i, s)| (SymId(i as u32), s))
    }

    /// The velocity symbol of a coordinate. [`Symbols::add_coordinate`] adds it
    /// right after the coordinate (no name lookup: this is on the derivation's path).
    pub fn velocity(&self, coordinate: SymId) -> SymId {
        let v = SymId(coordinate.0 + 1);
        assert!(
            matches!(self.list.get(v.index()).map(|s| s.kind), Some(SymbolKind::Velocity(q)) if q == coordinate),
            "every coordinate has a velocity"
        );
        v
    }

    /// The acceleration symbol of a coordinate, added right after its velocity.
    pub fn acceleration(&self, coordinate: SymId) -> SymId {
        let a = SymId(coordinate.0 + 2);
        assert!(
            matches!(self.list.get(a.index()).map(|s| s.kind), Some(SymbolKind::Acceleration(q)) if q == coordinate),
            "every coordinate has an acceleration"
        );
        a
    }

    /// How a symbol changes in time.
    pub fn rate(&self, id: SymId) -> Rate {
        match self.get(id).kind {
            SymbolKind::Parameter | SymbolKind::Free | SymbolKind::InverseMass => Rate::Zero,
            SymbolKind::Coordinate(_) => Rate::Symbol(self.velocity(id)),
            SymbolKind::Velocity(q) => Rate::Symbol(self.acceleration(q)),
            SymbolKind::Acceleration(_) | SymbolKind::Field => Rate::Unknown,
        }
    }

    /// Whether a symbol may appear inside `sin`/`cos` (coordinates only).
    pub fn is_coordinate(&self, id: SymId) -> bool {
        matches!(self.get(id).kind, SymbolKind::Coordinate(_))
    }
}

impl fmt::Display for SymId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}
