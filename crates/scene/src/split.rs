//! Cuts the `[[lights]]` tables out of a scene file so that each is parsed on its own.
//!
//! toml parses a whole document into a tree that costs about 2.7 KB a light (a 1M-light
//! file of 109 MiB took 2.8 GB); a light parsed alone into `LightFile` keeps 56 bytes.
//! Everything else (film, camera, materials, geometry) is parsed as one document as before.

/// The scene text with every `[[lights]]` table replaced by blank lines (so that toml's
/// line numbers stay right), and the light tables in file order with their first line.
pub(crate) struct Split<'a> {
    pub rest: String,
    pub lights: Vec<(usize, &'a str)>,
}

/// A header line, `[[lights]]` or `[lights.x]`, with spaces and a comment removed.
fn header(line: &str) -> Option<String> {
    let t = line.trim_start();
    if !t.starts_with('[') {
        return None;
    }
    // A header holds no quotes in our format; a quoted key falls back to the whole parse.
    let end = t.find('#').unwrap_or(t.len());
    Some(t[..end].chars().filter(|c| !c.is_whitespace()).collect())
}

/// Splits `text`, or returns None when its shape is not the plain one this handles (a
/// multi-line string or array around a header, quoted headers): the caller then parses
/// the whole text, which is always right and only costs memory.
pub(crate) fn split(text: &str) -> Option<Split<'_>> {
    let mut rest = String::with_capacity(text.len().min(1 << 20));
    let mut lights: Vec<(usize, &str)> = Vec::new();
    // Byte range of the light table being read, and its first line (1-based).
    let mut open: Option<(usize, usize)> = None;
    let mut depth = 0i64; // brackets open outside strings and comments, to skip arrays
    let mut offset = 0;
    for (k, line) in text.split_inclusive('\n').enumerate() {
        if line.contains("\"\"\"") || line.contains("'''") {
            return None;
        }
        let h = if depth == 0 { header(line) } else { None };
        if let Some(h) = &h {
            if h.contains('"') || h.contains('\'') {
                return None;
            }
            let sub = h.starts_with("[lights.") || h.starts_with("[[lights.");
            if !sub {
                if let Some((start, first)) = open.take() {
                    lights.push((first, &text[start..offset]));
                }
                if h == "[[lights]]" {
                    open = Some((offset, k + 1));
                }
            }
        }
        if open.is_some() {
            rest.extend(std::iter::repeat_n('\n', line.ends_with('\n') as usize));
        } else {
            rest.push_str(line);
        }
        if h.is_none() {
            depth += bracket_balance(line)?;
        }
        offset += line.len();
    }
    if let Some((start, first)) = open {
        lights.push((first, &text[start..]));
    }
    Some(Split { rest, lights })
}

/// Brackets opened minus closed on a value line, outside strings and comments.
fn bracket_balance(line: &str) -> Option<i64> {
    let mut n = 0;
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for c in line.chars() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None => match c {
                '"' | '\'' => quote = Some(c),
                '#' => break,
                '[' => n += 1,
                ']' => n -= 1,
                _ => {}
            },
        }
    }
    // A string left open at the end of a line is not plain TOML: let toml say so.
    quote.is_none().then_some(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_tables_are_cut_out_and_line_numbers_kept() {
        let text = "a = [\n  [1],\n]\n[[lights]]\nx = 1 # [[lights]]\n[[lights]] # c\nx = [\n2]\n[film]\nw = 1\n[[ lights ]]\nx = 3\n";
        let s = split(text).unwrap();
        assert_eq!(
            s.lights,
            vec![
                (4, "[[lights]]\nx = 1 # [[lights]]\n"),
                (6, "[[lights]] # c\nx = [\n2]\n"),
                (11, "[[ lights ]]\nx = 3\n")
            ]
        );
        assert_eq!(s.rest, "a = [\n  [1],\n]\n\n\n\n\n\n[film]\nw = 1\n\n\n");
        assert_eq!(s.rest.lines().count(), text.lines().count());
    }

    #[test]
    fn unusual_shapes_fall_back_to_the_whole_parse() {
        assert!(split("s = \"\"\"\n[[lights]]\n\"\"\"\n").is_none());
        assert!(split("[[\"lights\"]]\nx = 1\n").is_none());
        assert!(split("s = \"open\n[[lights]]\n").is_none());
        // A header-looking line inside an array is not a header.
        let s = split("a = [\n[[lights]]\n]\n").unwrap();
        assert!(s.lights.is_empty());
    }

    #[test]
    fn sub_tables_of_a_light_stay_with_it() {
        let s = split("[[lights]]\nx = 1\n[[lights.keys]]\nt = 0\n[film]\n").unwrap();
        assert_eq!(
            s.lights,
            vec![(1, "[[lights]]\nx = 1\n[[lights.keys]]\nt = 0\n")]
        );
    }
}
