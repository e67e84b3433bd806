//! Prints the column tables of `schemas/{cases,harmonics,histories}.md` from the column lists
//! of the code (`src/dataset/tables.rs`), for pasting after a column change:
//! `cargo run --example schema_tables -- cases`. A test checks the documents against the files.

use rotorfault::dataset::{Table, tables};

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "cases".into());
    let Some(t) = Table::ALL.into_iter().find(|t| t.name() == which) else {
        eprintln!("usage: schema_tables cases|harmonics|histories");
        std::process::exit(2);
    };
    println!("| column | type | nullable | unit | meaning |\n|---|---|---|---|---|");
    for c in tables::columns(t) {
        println!(
            "| `{}` | {} | {} | {} | {} |",
            c.name,
            tables::type_text(&c.kind.data_type()),
            if c.nullable { "yes" } else { "no" },
            if c.unit.is_empty() { "-" } else { c.unit },
            c.meaning
        );
    }
}
