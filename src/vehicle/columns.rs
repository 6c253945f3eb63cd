//! A time-series column of a model's rows ([`Column`]): name (unit as suffix), kind and
//! getter. Each model has its one table of them (`quasi_static::COLUMNS`,
//! `dynamic::COLUMNS`), which the CSV writer and the charts read; adding a column is one
//! entry there.

/// How a column's values are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A real number.
    Real,
    /// A 0/1 flag.
    Flag,
}

/// One time-series column of rows `R`.
pub struct Column<R> {
    /// Header name, unit as suffix.
    pub name: &'static str,
    /// Real or flag.
    pub kind: ColumnKind,
    /// The value of a row (a flag is 0 or 1).
    pub get: fn(&R) -> f64,
}

impl<R> Clone for Column<R> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<R> Copy for Column<R> {}

impl<R> std::fmt::Debug for Column<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Column")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .finish()
    }
}

/// A real-valued column.
pub const fn real<R>(name: &'static str, get: fn(&R) -> f64) -> Column<R> {
    Column {
        name,
        kind: ColumnKind::Real,
        get,
    }
}

/// A 0/1 column.
pub const fn flag<R>(name: &'static str, get: fn(&R) -> f64) -> Column<R> {
    Column {
        name,
        kind: ColumnKind::Flag,
        get,
    }
}

/// A flag's value.
pub fn bit(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// The column of `table` named `name`.
pub fn find<R>(table: &'static [Column<R>], name: &str) -> Option<&'static Column<R>> {
    table.iter().find(|c| c.name == name)
}
