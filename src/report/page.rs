//! The report's page: its sections in order, each section's HTML as the builders push it, the
//! style sheet and the table-sorting script.

use super::chart::esc;
use super::data::RunData;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The sections every report has, in order: (id, heading). A section without data says why.
pub const SECTIONS: &[(&str, &str)] = &[
    ("verdict", "Verdict"),
    ("damage", "Lifetime damage"),
    ("summary", "Run details"),
    ("damage-table", "Lifetime damage table"),
    ("fleet", "Fleet"),
    ("ldd", "Load-duration distributions"),
    ("series", "Time series"),
    ("spectra", "Spectra"),
    ("uncertain", "Uncertain inputs"),
    ("campbell", "Campbell diagram"),
    ("wind", "Wind"),
];

#[derive(Default)]
pub(super) struct Page {
    pub(super) sections: BTreeMap<&'static str, String>,
    pub(super) figures: usize,
}

impl Page {
    pub(super) fn push(&mut self, id: &'static str, html: &str) {
        self.sections.entry(id).or_default().push_str(html);
    }

    pub(super) fn figure(&mut self, id: &'static str, svg: &str, caption: &str) {
        self.figures += 1;
        self.push(
            id,
            &format!(
                "<figure>{svg}<figcaption>{}</figcaption></figure>\n",
                esc(caption)
            ),
        );
    }

    pub(super) fn note(&mut self, id: &'static str, text: &str) {
        self.push(id, &format!("<p class=\"note\">{}</p>\n", esc(text)));
    }

    pub(super) fn html(&self, data: &RunData) -> String {
        let study = data.manifests[0]["study"].as_str().unwrap_or("study");
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>drivelanes report: {}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>drivelanes report: {}</h1>\n<nav>",
            esc(study),
            esc(study)
        );
        // The fleet page only where the run has a fleet table, the uncertain inputs only where
        // the study has them.
        let sections = || {
            SECTIONS.iter().filter(|(id, _)| {
                !matches!(*id, "fleet" | "uncertain") || self.sections.contains_key(id)
            })
        };
        for (id, title) in sections() {
            let _ = write!(h, "<a href=\"#{id}\">{}</a> ", esc(title));
        }
        h.push_str("</nav>\n");
        for (id, title) in sections() {
            let _ = write!(
                h,
                "<section id=\"{id}\">\n<h2>{}</h2>\n{}</section>\n",
                esc(title),
                self.sections.get(id).map_or("", String::as_str)
            );
        }
        let _ = write!(h, "<script>{SORT_SCRIPT}</script>\n</body>\n</html>\n");
        h
    }
}

const CSS: &str = "body{font-family:sans-serif;font-size:16px;max-width:940px;margin:1em auto;padding:0 1em;color:#222}\
nav a{margin-right:.8em}h2{border-bottom:1px solid #ccc;margin-top:1.6em}.lead{font-size:1.05em}\
figure{margin:1em 0}figcaption{font-size:.9em;color:#444}svg{max-width:100%;height:auto}\
table{border-collapse:collapse;font-size:.85em}td,th{border:1px solid #ccc;padding:2px 6px}\
td.n{text-align:right;white-space:nowrap;font-variant-numeric:tabular-nums}th{background:#f2f2f2}\
table.sortable th{cursor:pointer}tr.distinct-yes td{font-weight:bold}#verdict-table td{white-space:nowrap}\
.scroll{overflow-x:auto}.note{color:#555;font-style:italic}.grid{display:flex;flex-wrap:wrap;gap:8px}\
td.note{min-width:26em}.grid2 figure{width:460px!important}.grid figure{width:300px;margin:0}.grid figcaption{font-size:.8em}dl{display:grid;grid-template-columns:max-content auto;gap:2px 12px}\
dt{font-weight:bold}dd{margin:0}";

/// Click a column heading to sort by it; numeric columns sort by their exact values.
const SORT_SCRIPT: &str = "document.querySelectorAll('table.sortable th').forEach(function(th,i){th.addEventListener('click',function(){var b=th.closest('table').tBodies[0],r=Array.prototype.slice.call(b.rows),d=th.dataset.dir=th.dataset.dir==='a'?'d':'a',n=th.dataset.num==='1';r.sort(function(x,y){var p=x.cells[i],q=y.cells[i],u=n?parseFloat(p.dataset.value):p.textContent,v=n?parseFloat(q.dataset.value):q.textContent;if(n){u=isNaN(u)?-Infinity:u;v=isNaN(v)?-Infinity:v;return d==='a'?u-v:v-u}return d==='a'?u.localeCompare(v):v.localeCompare(u)});r.forEach(function(x){b.appendChild(x)})})});";

/// A number as the table shows it: four significant digits, the exact value beside it for
/// sorting and checking.
pub(super) fn num_cell(v: Option<f64>, display: impl Fn(f64) -> String) -> String {
    match v {
        Some(x) if x.is_finite() => {
            format!("<td class=\"n\" data-value=\"{x}\">{}</td>", display(x))
        }
        _ => "<td class=\"n\" data-value=\"\">–</td>".to_string(),
    }
}
