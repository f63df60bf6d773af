//! Setting one key of a scenario file by its path (`shapes.pellet.template`,
//! `fill[0].placement`, `simulation.contact.rolling`, `interactions[1].friction`), keeping the
//! rest of the file, its comments and layout as written: the points of a study or a sweep are
//! the base file with some keys changed.

use toml_edit::{DocumentMut, Item, TableLike, Value};

/// Why a key cannot be set.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EditError {
    /// The file is not TOML.
    #[error("is not valid TOML: {0}")]
    Toml(String),
    /// The path is not of the form `a.b[2].c`.
    #[error("`{0}` is not a key path (write it as section.key, list[index].key, ...)")]
    BadPath(String),
    /// A section or entry on the way does not exist.
    #[error("`{path}`: {what}")]
    Missing {
        /// The path.
        path: String,
        /// What is missing.
        what: String,
    },
}

/// One step of a key path: a key, optionally indexing a list (`fill[0]`).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Segment {
    key: String,
    index: Option<usize>,
}

fn segments(path: &str) -> Result<Vec<Segment>, EditError> {
    let bad = || EditError::BadPath(path.to_string());
    path.split('.')
        .map(|part| {
            let (key, index) = match part.split_once('[') {
                Some((key, rest)) => {
                    let index = rest
                        .strip_suffix(']')
                        .and_then(|i| i.parse::<usize>().ok())
                        .ok_or_else(bad)?;
                    (key, Some(index))
                }
                None => (part, None),
            };
            if key.is_empty()
                || !key
                    .chars()
                    .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
            {
                return Err(bad());
            }
            Ok(Segment {
                key: key.to_string(),
                index,
            })
        })
        .collect()
}

/// `source` with the key at `path` set to `value` (added when the last key is missing; every
/// section on the way must exist). A comment after the old value is kept.
pub fn set_key(source: &str, path: &str, value: Value) -> Result<String, EditError> {
    let mut doc: DocumentMut = source
        .parse()
        .map_err(|e: toml_edit::TomlError| EditError::Toml(e.message().to_string()))?;
    let segs = segments(path)?;
    set_in(doc.as_table_mut(), &segs, value, path)?;
    Ok(doc.to_string())
}

/// Sets `segs` below `table`.
fn set_in(
    table: &mut dyn TableLike,
    segs: &[Segment],
    value: Value,
    path: &str,
) -> Result<(), EditError> {
    let missing = |what: String| EditError::Missing {
        path: path.to_string(),
        what,
    };
    let (seg, rest) = segs
        .split_first()
        .ok_or_else(|| EditError::BadPath(path.into()))?;
    if rest.is_empty() && seg.index.is_none() {
        match table.get_mut(&seg.key) {
            Some(existing) => {
                let mut value = value;
                if let Some(old) = existing.as_value() {
                    *value.decor_mut() = old.decor().clone();
                }
                *existing = Item::Value(value);
            }
            None => {
                table.insert(&seg.key, Item::Value(value));
            }
        }
        return Ok(());
    }
    let child = table
        .get_mut(&seg.key)
        .ok_or_else(|| missing(format!("there is no `{}`", seg.key)))?;
    let Some(i) = seg.index else {
        let inner = child
            .as_table_like_mut()
            .ok_or_else(|| missing(format!("`{}` is not a table", seg.key)))?;
        return set_in(inner, rest, value, path);
    };
    let entries = |len: usize| missing(format!("`{}` has {len} entries, not {}", seg.key, i + 1));
    if let Some(tables) = child.as_array_of_tables_mut() {
        let len = tables.len();
        let entry = tables.get_mut(i).ok_or_else(|| entries(len))?;
        if rest.is_empty() {
            return Err(missing(format!(
                "`{}[{i}]` is a table, not a value",
                seg.key
            )));
        }
        return set_in(entry, rest, value, path);
    }
    let array = child
        .as_array_mut()
        .ok_or_else(|| missing(format!("`{}` is not a list", seg.key)))?;
    let len = array.len();
    let entry = array.get_mut(i).ok_or_else(|| entries(len))?;
    if rest.is_empty() {
        let mut value = value;
        *value.decor_mut() = entry.decor().clone();
        *entry = value;
        return Ok(());
    }
    let inline = entry
        .as_inline_table_mut()
        .ok_or_else(|| missing(format!("`{}[{i}]` is not a table", seg.key)))?;
    set_in(inline, rest, value, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"# a comment kept
[simulation]
duration = "61 s"   # the duration
contact = { law = "hertz-mindlin", rolling = "own-spin" }

[shapes.pellet]
kind = "clump"
template = "pellet-4s"

[[fill]]
shape = "pellet"
placement = "front"

[[fill]]
shape = "pellet"
count = 10
"#;

    #[test]
    fn keys_of_sections_inline_tables_and_lists_of_tables_are_set_in_place() {
        let out = set_key(BASE, "shapes.pellet.template", Value::from("pellet-1s")).unwrap();
        assert!(out.contains("template = \"pellet-1s\"") && out.starts_with("# a comment kept"));
        let out = set_key(&out, "simulation.duration", Value::from("20 s")).unwrap();
        assert!(
            out.contains("duration = \"20 s\"   # the duration"),
            "{out}"
        );
        let out = set_key(&out, "simulation.contact.rolling", Value::from("relative")).unwrap();
        assert!(out.contains("rolling = \"relative\""), "{out}");
        let out = set_key(&out, "fill[1].count", Value::from(20)).unwrap();
        let out = set_key(&out, "fill[0].placement", Value::from("middle")).unwrap();
        assert!(
            out.contains("placement = \"middle\"") && out.contains("count = 20"),
            "{out}"
        );
        let out = set_key(&out, "simulation.seed", Value::from(7)).unwrap();
        assert!(out.contains("seed = 7"));
        let doc: DocumentMut = out.parse().unwrap();
        assert_eq!(doc["fill"].as_array_of_tables().unwrap().len(), 2);
    }

    #[test]
    fn a_path_that_leads_nowhere_is_an_error_that_says_where() {
        assert!(matches!(
            set_key(BASE, "fill[5].count", Value::from(1)),
            Err(EditError::Missing { what, .. }) if what.contains("has 2 entries")
        ));
        assert!(matches!(
            set_key(BASE, "geometry.drum.material", Value::from("x")),
            Err(EditError::Missing { what, .. }) if what.contains("no `geometry`")
        ));
        assert!(matches!(
            set_key(BASE, "fill[x].count", Value::from(1)),
            Err(EditError::BadPath(_))
        ));
        assert!(matches!(
            set_key(BASE, "a..b", Value::from(1)),
            Err(EditError::BadPath(_))
        ));
    }
}
