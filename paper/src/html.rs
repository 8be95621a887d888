//! `paper.html`: the Markdown of `paper.md` (headings, lists, tables, images, bold, code)
//! rendered as one self-contained page.

use std::fmt::Write as _;

use report::svg::escape;

/// Inline markup: `**bold**`, `` `code` ``, `*em*`.
fn inline(text: &str) -> String {
    let e = escape(text);
    let mut out = String::new();
    let mut rest = e.as_str();
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("**") {
            if let Some(end) = r.find("**") {
                let _ = write!(out, "<strong>{}</strong>", &r[..end]);
                rest = &r[end + 2..];
                continue;
            }
        }
        if let Some(r) = rest.strip_prefix('`') {
            if let Some(end) = r.find('`') {
                let _ = write!(out, "<code>{}</code>", &r[..end]);
                rest = &r[end + 1..];
                continue;
            }
        }
        if let Some(r) = rest.strip_prefix('*') {
            if let Some(end) = r.find('*') {
                let _ = write!(out, "<em>{}</em>", &r[..end]);
                rest = &r[end + 1..];
                continue;
            }
        }
        let c = rest.chars().next().expect("non-empty");
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

fn cells(line: &str) -> Vec<&str> {
    let t = line.trim().trim_start_matches('|').trim_end_matches('|');
    t.split('|').map(str::trim).collect()
}

/// Render the Markdown subset written by [`super::report::markdown`].
pub fn render(markdown: &str, title: &str) -> String {
    let mut body = String::new();
    let mut in_list = false;
    let mut table: Vec<&str> = Vec::new();
    let flush_table = |body: &mut String, table: &mut Vec<&str>| {
        if table.is_empty() {
            return;
        }
        body.push_str("<table>\n");
        for (i, row) in table.iter().enumerate() {
            if i == 1 {
                continue; // the |---| separator
            }
            let tag = if i == 0 { "th" } else { "td" };
            body.push_str("<tr>");
            for c in cells(row) {
                let _ = write!(body, "<{tag}>{}</{tag}>", inline(c));
            }
            body.push_str("</tr>\n");
        }
        body.push_str("</table>\n");
        table.clear();
    };
    for line in markdown.lines() {
        if line.starts_with('|') {
            table.push(line);
            continue;
        }
        flush_table(&mut body, &mut table);
        let is_item = line.starts_with("- ");
        if in_list && !is_item {
            body.push_str("</ul>\n");
            in_list = false;
        }
        if let Some(h) = line.strip_prefix("### ") {
            let _ = writeln!(body, "<h3>{}</h3>", inline(h));
        } else if let Some(h) = line.strip_prefix("## ") {
            let _ = writeln!(body, "<h2>{}</h2>", inline(h));
        } else if let Some(h) = line.strip_prefix("# ") {
            let _ = writeln!(body, "<h1>{}</h1>", inline(h));
        } else if let Some(item) = line.strip_prefix("- ") {
            if !in_list {
                body.push_str("<ul>\n");
                in_list = true;
            }
            let _ = writeln!(body, "<li>{}</li>", inline(item));
        } else if let Some(img) = line.strip_prefix("![") {
            let (alt, rest) = img.split_once("](").unwrap_or((img, ""));
            let src = rest.trim_end_matches(')');
            let _ = writeln!(
                body,
                r#"<p><img alt="{}" src="{}"></p>"#,
                escape(alt),
                escape(src)
            );
        } else if !line.trim().is_empty() {
            let _ = writeln!(body, "<p>{}</p>", inline(line));
        }
    }
    flush_table(&mut body, &mut table);
    if in_list {
        body.push_str("</ul>\n");
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\
         body{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;line-height:1.4}}\
         table{{border-collapse:collapse;margin:1em 0;font-size:0.9em}}td,th{{border:1px solid #ccc;padding:3px 6px}}\
         th{{background:#f0f0f0}}img{{max-width:100%}}code{{background:#f4f4f4}}</style></head><body>\n{}</body></html>\n",
        escape(title),
        body
    )
}
