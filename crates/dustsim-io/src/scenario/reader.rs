//! A reader over the parsed TOML document that records every problem (with the key's path and
//! span) instead of stopping at the first, and reports unknown keys with the closest valid name.

use std::cell::RefCell;
use std::ops::Range;

use dustsim_core::math::DVec3;
use toml_edit::{Item, TableLike, Value};

use super::diagnostics::{Diagnostics, closest, echo};
use crate::units::{Dimension, QuantityError, parse_quantity};

/// A table of the scenario (a `[section]` or an inline `{ ... }`), with its path.
pub struct Node<'a> {
    table: &'a dyn TableLike,
    /// Full path of the table, e.g. `materials.pe` (empty for the top level).
    pub path: String,
    /// Where the table is in the file.
    pub span: Option<Range<usize>>,
    used: RefCell<Vec<String>>,
}

/// What `Node::value` found.
pub struct Found<'a> {
    /// The item.
    pub item: &'a Item,
    /// Its full path.
    pub path: String,
    /// Its span (the value's; the key's when the value has none).
    pub span: Option<Range<usize>>,
}

impl Found<'_> {
    /// The value as written, for messages.
    pub fn text(&self) -> String {
        echo(self.item.to_string().trim())
    }
}

impl<'a> Node<'a> {
    /// The top-level table.
    pub fn root(table: &'a dyn TableLike) -> Self {
        Self::new(table, String::new(), None)
    }

    fn new(table: &'a dyn TableLike, path: String, span: Option<Range<usize>>) -> Self {
        Self {
            table,
            path,
            span,
            used: RefCell::new(Vec::new()),
        }
    }

    /// The full path of key `key` of this table.
    pub fn path_of(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// The item at `key`, marked as used.
    pub fn value(&self, key: &str) -> Option<Found<'a>> {
        let (k, item) = self.table.get_key_value(key)?;
        self.used.borrow_mut().push(key.to_string());
        let span = item_span(item).or_else(|| k.span());
        Some(Found {
            item,
            path: self.path_of(key),
            span,
        })
    }

    /// Whether `key` is present.
    pub fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// Records that `key` is missing.
    pub fn missing(&self, d: &mut Diagnostics, key: &str, hint: &str) {
        d.error(
            &self.path_of(key),
            self.span.clone(),
            "is missing",
            Some(hint.to_string()),
        );
    }

    /// A quantity of `dimension`: a plain number (SI) or a string with a unit.
    pub fn quantity(&self, d: &mut Diagnostics, key: &str, dimension: Dimension) -> Option<f64> {
        let found = self.value(key)?;
        quantity_of(d, &found, found.item.as_value(), dimension)
    }

    /// A required quantity; `example` (e.g. `"60 s"`) goes into the hint when it is missing.
    pub fn required_quantity(
        &self,
        d: &mut Diagnostics,
        key: &str,
        dimension: Dimension,
        example: &str,
    ) -> Option<f64> {
        if !self.has(key) {
            self.missing(d, key, &format!("add {key} = {example}"));
            return None;
        }
        self.quantity(d, key, dimension)
    }

    /// A string.
    pub fn string(&self, d: &mut Diagnostics, key: &str) -> Option<String> {
        let found = self.value(key)?;
        match found.item.as_str() {
            Some(s) => Some(s.to_string()),
            None => {
                d.error(
                    &found.path,
                    found.span.clone(),
                    format!("= {} is not a string", found.text()),
                    None,
                );
                None
            }
        }
    }

    /// One of `choices`.
    pub fn choice(&self, d: &mut Diagnostics, key: &str, choices: &[&str]) -> Option<String> {
        let found = self.value(key)?;
        let text = found.item.as_str().map(str::to_string);
        match text {
            Some(s) if choices.contains(&s.as_str()) => Some(s),
            _ => {
                let hint = text
                    .as_deref()
                    .and_then(|s| closest(s, choices))
                    .map(|c| format!("did you mean \"{c}\"?"));
                d.error(
                    &found.path,
                    found.span.clone(),
                    format!("= {} is not one of: {}", found.text(), quoted(choices)),
                    hint,
                );
                None
            }
        }
    }

    /// A boolean.
    pub fn boolean(&self, d: &mut Diagnostics, key: &str) -> Option<bool> {
        let found = self.value(key)?;
        match found.item.as_bool() {
            Some(b) => Some(b),
            None => {
                d.error(
                    &found.path,
                    found.span.clone(),
                    format!("= {} is not true or false", found.text()),
                    None,
                );
                None
            }
        }
    }

    /// A non-negative integer.
    pub fn count(&self, d: &mut Diagnostics, key: &str) -> Option<u64> {
        let found = self.value(key)?;
        match found.item.as_integer() {
            Some(n) if n >= 0 => Some(n as u64),
            _ => {
                d.error(
                    &found.path,
                    found.span.clone(),
                    format!("= {} is not a whole number >= 0", found.text()),
                    None,
                );
                None
            }
        }
    }

    /// A vector of three quantities of `dimension`, e.g. `[0, 0, -9.81]` or `["0 mm", "0 mm", "5 mm"]`.
    pub fn vector(&self, d: &mut Diagnostics, key: &str, dimension: Dimension) -> Option<DVec3> {
        let found = self.value(key)?;
        let Some(array) = found.item.as_array().filter(|a| a.len() == 3) else {
            d.error(
                &found.path,
                found.span.clone(),
                format!("= {} is not a list of three numbers", found.text()),
                Some(format!("write it as [x, y, z] in {}", dimension.si_unit())),
            );
            return None;
        };
        let mut out = [0.0; 3];
        let mut ok = true;
        for (k, v) in array.iter().enumerate() {
            let component = Found {
                item: found.item,
                path: format!("{}[{k}]", found.path),
                span: v.span().or_else(|| found.span.clone()),
            };
            match quantity_of(d, &component, Some(v), dimension) {
                Some(x) => out[k] = x,
                None => ok = false,
            }
        }
        ok.then(|| DVec3::from_array(out))
    }

    /// A list of quantities of `dimension`, e.g. `["0 deg", "45 deg"]`.
    pub fn quantities(
        &self,
        d: &mut Diagnostics,
        key: &str,
        dimension: Dimension,
    ) -> Option<Vec<f64>> {
        let found = self.value(key)?;
        let Some(array) = found.item.as_array() else {
            d.error(
                &found.path,
                found.span.clone(),
                format!("= {} is not a list", found.text()),
                Some(format!(
                    "write it as [a, b, ...] in {}",
                    dimension.si_unit()
                )),
            );
            return None;
        };
        let mut out = Vec::with_capacity(array.len());
        let mut ok = true;
        for (k, v) in array.iter().enumerate() {
            let component = Found {
                item: found.item,
                path: format!("{}[{k}]", found.path),
                span: v.span().or_else(|| found.span.clone()),
            };
            match quantity_of(d, &component, Some(v), dimension) {
                Some(x) => out.push(x),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// A list of strings.
    pub fn strings(&self, d: &mut Diagnostics, key: &str) -> Option<Vec<String>> {
        let found = self.value(key)?;
        let list = found.item.as_array().and_then(|a| {
            a.iter()
                .map(|v| v.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>()
        });
        if list.is_none() {
            d.error(
                &found.path,
                found.span.clone(),
                format!("= {} is not a list of strings", found.text()),
                Some("e.g. [\"drum\", \"drum-vanes\"]".into()),
            );
        }
        list
    }

    /// The table (or inline table) at `key`.
    pub fn child(&self, d: &mut Diagnostics, key: &str) -> Option<Node<'a>> {
        let found = self.value(key)?;
        match found.item.as_table_like() {
            Some(t) => Some(Node::new(t, found.path, found.span)),
            None => {
                d.error(
                    &found.path,
                    found.span.clone(),
                    format!("= {} is not a table", found.text()),
                    None,
                );
                None
            }
        }
    }

    /// The tables of an array of tables (`[[key]]`, or a list of inline tables).
    pub fn children(&self, d: &mut Diagnostics, key: &str) -> Vec<Node<'a>> {
        let Some(found) = self.value(key) else {
            return Vec::new();
        };
        if let Some(tables) = found.item.as_array_of_tables() {
            return tables
                .iter()
                .enumerate()
                .map(|(k, t)| Node::new(t, format!("{}[{k}]", found.path), t.span()))
                .collect();
        }
        if let Some(array) = found.item.as_array() {
            let mut out = Vec::new();
            for (k, v) in array.iter().enumerate() {
                match v.as_inline_table() {
                    Some(t) => out.push(Node::new(t, format!("{}[{k}]", found.path), t.span())),
                    None => d.error(
                        &format!("{}[{k}]", found.path),
                        v.span(),
                        "is not a table",
                        None,
                    ),
                }
            }
            return out;
        }
        d.error(
            &found.path,
            found.span.clone(),
            "is not a list of tables",
            Some(format!("write [[{key}]] sections")),
        );
        Vec::new()
    }

    /// Every entry of this table as a named sub-table (e.g. the materials under `[materials]`).
    pub fn named_children(&self, d: &mut Diagnostics) -> Vec<(String, Node<'a>)> {
        let keys: Vec<String> = self.table.iter().map(|(k, _)| k.to_string()).collect();
        keys.into_iter()
            .filter_map(|k| self.child(d, &k).map(|n| (k, n)))
            .collect()
    }

    /// Reports every key of this table that no getter asked for, with the closest allowed name.
    pub fn finish(&self, d: &mut Diagnostics, allowed: &[&str]) {
        let used = self.used.borrow();
        for (key, item) in self.table.iter() {
            if used.iter().any(|u| u == key) {
                continue;
            }
            let span = self
                .table
                .get_key_value(key)
                .and_then(|(k, _)| k.span())
                .or_else(|| item_span(item));
            let hint = match closest(key, allowed) {
                Some(c) => format!("did you mean `{c}`? allowed here: {}", allowed.join(", ")),
                None => format!("allowed here: {}", allowed.join(", ")),
            };
            d.error(&self.path_of(key), span, "is not a known key", Some(hint));
        }
    }
}

fn item_span(item: &Item) -> Option<Range<usize>> {
    match item {
        Item::Value(v) => v.span(),
        Item::Table(t) => t.span(),
        _ => item.span(),
    }
}

fn quoted(choices: &[&str]) -> String {
    choices
        .iter()
        .map(|c| format!("\"{c}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Reads a value as a quantity of `dimension`, recording a problem when it is not one.
fn quantity_of(
    d: &mut Diagnostics,
    found: &Found<'_>,
    value: Option<&Value>,
    dimension: Dimension,
) -> Option<f64> {
    let text = value.map_or_else(|| found.text(), |v| echo(v.to_string().trim()));
    let example = match dimension {
        Dimension::Dimensionless => "a number, e.g. 0.5".to_string(),
        _ => format!(
            "a number in {} or a string with a unit: {}",
            dimension.si_unit(),
            dimension.accepted_units()
        ),
    };
    let parsed = match value {
        Some(Value::Float(f)) => Ok(*f.value()),
        Some(Value::Integer(i)) => Ok(*i.value() as f64),
        Some(Value::String(s)) if dimension != Dimension::Dimensionless => {
            parse_quantity(s.value(), dimension)
        }
        _ => Err(QuantityError::NotANumber),
    };
    match parsed {
        Ok(x) if x.is_finite() => Some(x),
        Ok(_) => {
            d.error(
                &found.path,
                found.span.clone(),
                format!("= {text} is not finite"),
                Some(example),
            );
            None
        }
        Err(QuantityError::NotANumber) => {
            d.error(
                &found.path,
                found.span.clone(),
                format!("= {text} is not {dimension}"),
                Some(example),
            );
            None
        }
        Err(QuantityError::UnknownUnit(unit)) => {
            d.error(
                &found.path,
                found.span.clone(),
                format!("= {text}: \"{}\" is not a unit of {dimension}", echo(&unit)),
                Some(format!("use one of: {}", dimension.accepted_units())),
            );
            None
        }
    }
}
