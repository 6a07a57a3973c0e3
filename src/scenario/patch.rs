//! Patching a study's TOML before it is read: `--set KEY=VALUE` and the `[variants.NAME]`
//! tables. An array of named tables (`[[drivetrain.stages]]`, each with its `name`) is addressed
//! by its elements' names, so that one key of one stage can change without restating the list:
//! `--set drivetrain.stages.hss.face_width_m=0.4`, or `[variants.X.drivetrain.stages.hss]`.

use crate::error::{nearest, InputError};

/// `--set a.b.c=VALUE`: VALUE is read as a TOML value (number, bool, array...) or else a string.
/// Returns the key as the study's reader reports it, list elements by index
/// (`drivetrain.stages[2].face_width_m`), so that a message about it can point at the `--set`.
pub fn apply_override(
    table: &mut toml::Table,
    key: &str,
    value: &str,
) -> std::result::Result<String, InputError> {
    let parsed: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let source = format!("--set {key}={value}");
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(
            InputError::new("--set", format!("`{key}` is not a dotted key path"))
                .help("write --set section.key=value, e.g. --set study.duration_s=10"),
        );
    }
    if let Some(p) = parts.iter().find(|p| p.contains('[')) {
        return Err(InputError::new(
            &source,
            format!("`{p}` in `{key}`: list elements are addressed by their name, not an index"),
        )
        .key(key)
        .help("e.g. --set drivetrain.stages.hss.face_width_m=0.4 for the stage named `hss`"));
    }
    let mut cur = table;
    let mut indexed = String::new();
    let mut i = 0;
    // Not a `for`: an array's element name takes a part of its own.
    while i + 1 < parts.len() {
        let p = parts[i];
        let at = parts[..=i].join(".");
        if !indexed.is_empty() {
            indexed.push('.');
        }
        indexed.push_str(p);
        let entry = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = match entry {
            toml::Value::Table(t) => t,
            toml::Value::Array(items) => {
                // The next part names an element: the array's own key is a list of named tables.
                if i + 2 >= parts.len() {
                    return Err(InputError::new(
                        &source,
                        format!("`{at}` is a list of named tables; `{key}` names an element, not one of its keys"),
                    )
                    .key(key)
                    .help(format!("set one key of it, e.g. --set {key}.<key>=VALUE")));
                }
                i += 1;
                let (index, element) = named_element(items, &at, parts[i]).map_err(|mut e| {
                    e.source = source.clone();
                    e.key(key)
                })?;
                indexed.push_str(&format!("[{index}]"));
                element
            }
            _ => {
                return Err(InputError::new(
                    &source,
                    format!("`{p}` in `{key}` is a value, not a table"),
                )
                .key(key))
            }
        };
        i += 1;
    }
    let last = parts[parts.len() - 1];
    cur.insert(last.to_string(), parsed);
    if !indexed.is_empty() {
        indexed.push('.');
    }
    indexed.push_str(last);
    Ok(indexed)
}

/// Deep merge of a variant's table over the study's: tables merge key by key, a table over a
/// list of named tables patches the elements it names, everything else replaces. `at` is the
/// key path of `over` in the study file, for messages.
pub fn merge(
    base: &mut toml::Table,
    over: &toml::Table,
    at: &str,
) -> std::result::Result<(), InputError> {
    for (k, v) in over {
        let path = format!("{at}.{k}");
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o, &path)?,
            (Some(toml::Value::Array(items)), toml::Value::Table(o))
                if items.iter().all(|e| e.get("name").is_some()) =>
            {
                for (name, patch) in o {
                    let toml::Value::Table(patch) = patch else {
                        return Err(InputError::new(
                            "",
                            format!("`{path}.{name}` should be a table of the keys to change in `{name}`"),
                        )
                        .key(format!("{path}.{name}")));
                    };
                    let (_, element) = named_element(items, &path, name)
                        .map_err(|e| e.key(format!("{path}.{name}")))?;
                    merge(element, patch, &format!("{path}.{name}"))?;
                }
            }
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
    Ok(())
}

/// The element of a list of named tables (`at`) whose `name` is `name`, with its index.
fn named_element<'a>(
    items: &'a mut [toml::Value],
    at: &str,
    name: &str,
) -> std::result::Result<(usize, &'a mut toml::Table), InputError> {
    let names: Vec<String> = items
        .iter()
        .filter_map(|e| e.get("name").and_then(|n| n.as_str()).map(str::to_string))
        .collect();
    let found = items
        .iter_mut()
        .enumerate()
        .filter_map(|(i, e)| e.as_table_mut().map(|t| (i, t)))
        .find(|(_, t)| t.get("name").and_then(|n| n.as_str()) == Some(name));
    found.ok_or_else(|| {
        let mut err = InputError::new(
            "",
            format!(
                "`{at}` has no element named `{name}` (its names: {})",
                names.join(", ")
            ),
        );
        err = match nearest(name, names.iter().map(String::as_str)) {
            Some(n) => err.help(format!("did you mean `{n}`?")),
            None => err.help(format!("address an element of `{at}` by its `name`")),
        };
        err
    })
}

/// The value at `key` in `table` (list elements of named tables addressed by name, as `--set`
/// addresses them), if the table writes it.
pub fn value_at<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = table;
    let mut i = 0;
    while i + 1 < parts.len() {
        cur = match cur.get(parts[i])? {
            toml::Value::Table(t) => t,
            toml::Value::Array(items) => {
                i += 1;
                items
                    .iter()
                    .filter_map(|e| e.as_table())
                    .find(|t| t.get("name").and_then(|n| n.as_str()) == Some(parts[i]))?
            }
            _ => return None,
        };
        i += 1;
    }
    cur.get(parts[parts.len() - 1])
}

/// Whether a variant's partial study `over` sets `key`, or replaces a value or list it lies in.
pub fn sets(over: &toml::Table, key: &str) -> bool {
    let mut cur = over;
    for p in key.split('.') {
        match cur.get(p) {
            None => return false,
            Some(toml::Value::Table(t)) => cur = t,
            Some(_) => return true,
        }
    }
    true
}

/// Parses `KEY=VALUE` for `--set`.
pub fn parse_override(s: &str) -> std::result::Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not KEY=VALUE"))?;
    Ok((k.trim().to_string(), v.trim().to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stages() -> toml::Table {
        toml::from_str(
            "[[drivetrain.stages]]\nname = \"stage1\"\nteeth = 19\n\n[[drivetrain.stages]]\nname = \"hss\"\nface_width_m = 0.3\nteeth = 24\n",
        )
        .unwrap()
    }

    fn hss(t: &toml::Table) -> &toml::Table {
        t["drivetrain"]["stages"].as_array().unwrap()[1]
            .as_table()
            .unwrap()
    }

    #[test]
    fn set_patches_one_key_of_a_named_stage() {
        let mut t = stages();
        let indexed = apply_override(&mut t, "drivetrain.stages.hss.face_width_m", "0.4").unwrap();
        assert_eq!(indexed, "drivetrain.stages[1].face_width_m");
        assert_eq!(hss(&t)["face_width_m"].as_float(), Some(0.4));
        // The rest of the stage and the other stages are as they were.
        assert_eq!(hss(&t)["teeth"].as_integer(), Some(24));
        assert_eq!(t, {
            let mut u = stages();
            u["drivetrain"]["stages"].as_array_mut().unwrap()[1]
                .as_table_mut()
                .unwrap()
                .insert("face_width_m".into(), toml::Value::Float(0.4));
            u
        });
        let err = apply_override(&mut t, "drivetrain.stages.hs.face_width_m", "0.4").unwrap_err();
        assert!(
            err.message.contains("no element named `hs`"),
            "{}",
            err.message
        );
        assert!(err.message.contains("stage1, hss"), "{}", err.message);
        let err = apply_override(&mut t, "drivetrain.stages.hss", "0.4").unwrap_err();
        assert!(err.message.contains("names an element"), "{}", err.message);
    }

    #[test]
    fn a_variant_patches_one_key_of_a_named_stage() {
        let mut t = stages();
        let over: toml::Table =
            toml::from_str("[drivetrain.stages.hss]\nface_width_m = 0.45\n").unwrap();
        merge(&mut t, &over, "variants.X").unwrap();
        assert_eq!(hss(&t)["face_width_m"].as_float(), Some(0.45));
        assert_eq!(hss(&t)["teeth"].as_integer(), Some(24));
        assert_eq!(t["drivetrain"]["stages"].as_array().unwrap().len(), 2);
        // A whole list still replaces the list.
        let over: toml::Table = toml::from_str("[[drivetrain.stages]]\nname = \"only\"\n").unwrap();
        merge(&mut t, &over, "variants.X").unwrap();
        assert_eq!(t["drivetrain"]["stages"].as_array().unwrap().len(), 1);
        let over: toml::Table = toml::from_str("[drivetrain.stages.nope]\nteeth = 1\n").unwrap();
        let err = merge(&mut t, &over, "variants.X").unwrap_err();
        assert!(
            err.message.contains("no element named `nope`"),
            "{}",
            err.message
        );
    }
}
