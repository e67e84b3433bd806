//! An evaluation to show in the report: the JSON `rotorfault evaluate --format json` writes
//! (scores and confusion matrix), or that of `evaluate --sweep ... --format json` (robustness
//! curves). Only the fields the report draws are read; others are ignored, so a newer layout
//! with more fields still reads.

use serde::Deserialize;

/// Why an evaluation's text is not one.
#[derive(Debug, thiserror::Error)]
pub enum EvaluationError {
    #[error("{name}: not evaluate's JSON: {message}")]
    Json { name: String, message: String },
    #[error(
        "{name}: neither an evaluation (no `confusion`) nor a robustness sweep (no `axes`): write it with `rotorfault evaluate --format json` or `evaluate --sweep ... --format json`"
    )]
    Unknown { name: String },
    #[error("{name}: {field}: {message}")]
    Value {
        name: String,
        field: String,
        message: String,
    },
}

/// One evaluation.
#[derive(Clone, Debug, PartialEq)]
pub enum Evaluation {
    Scores { name: String, scores: ScoresJson },
    Sweep { name: String, sweep: SweepJson },
}

/// The scores of `evaluate --format json` the report shows.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ScoresJson {
    pub records: usize,
    pub moderate_records: usize,
    pub kind_accuracy: f64,
    pub blade_accuracy: f64,
    pub equivalent_accuracy: f64,
    pub confusion: Vec<ConfusionJson>,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ConfusionJson {
    /// The seeded fault (evaluate writes it as `true`).
    #[serde(rename = "true")]
    pub truth: String,
    pub predicted: String,
    pub count: usize,
}

/// The robustness curves of `evaluate --sweep ... --format json`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct SweepJson {
    pub holdout: String,
    pub axes: Vec<CurveJson>,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct CurveJson {
    pub label: String,
    pub points: Vec<PointJson>,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct PointJson {
    pub value: f64,
    pub kind_accuracy: f64,
    pub blade_accuracy: f64,
    pub right_correction: f64,
}

impl Evaluation {
    /// Reads `text`, named `name` in errors (the file's path).
    pub fn parse(name: &str, text: &str) -> Result<Self, EvaluationError> {
        let json = |e: serde_json::Error| EvaluationError::Json {
            name: name.to_string(),
            message: e.to_string(),
        };
        let v: serde_json::Value = serde_json::from_str(text).map_err(json)?;
        let e = if v.get("confusion").is_some() {
            Evaluation::Scores {
                name: name.to_string(),
                scores: serde_json::from_value(v).map_err(json)?,
            }
        } else if v.get("axes").is_some() {
            Evaluation::Sweep {
                name: name.to_string(),
                sweep: serde_json::from_value(v).map_err(json)?,
            }
        } else {
            return Err(EvaluationError::Unknown {
                name: name.to_string(),
            });
        };
        e.check()?;
        Ok(e)
    }

    /// Shares lie in [0, 1] and values are finite: a figure of garbage is refused, not drawn.
    fn check(&self) -> Result<(), EvaluationError> {
        let bad = |field: String, message: String| EvaluationError::Value {
            name: self.name().to_string(),
            field,
            message,
        };
        let share = |field: &str, v: f64| -> Result<(), EvaluationError> {
            if v.is_finite() && (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(bad(
                    field.to_string(),
                    format!("a share must lie in [0, 1], got {v}"),
                ))
            }
        };
        match self {
            Evaluation::Scores { scores: s, .. } => {
                share("kind_accuracy", s.kind_accuracy)?;
                share("blade_accuracy", s.blade_accuracy)?;
                share("equivalent_accuracy", s.equivalent_accuracy)?;
            }
            Evaluation::Sweep { sweep, .. } => {
                for (i, c) in sweep.axes.iter().enumerate() {
                    for (j, p) in c.points.iter().enumerate() {
                        let at = |f: &str| format!("axes[{i}].points[{j}].{f}");
                        if !p.value.is_finite() {
                            return Err(bad(at("value"), "not a finite number".into()));
                        }
                        share(&at("kind_accuracy"), p.kind_accuracy)?;
                        share(&at("blade_accuracy"), p.blade_accuracy)?;
                        share(&at("right_correction"), p.right_correction)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// The name it was read as.
    pub fn name(&self) -> &str {
        match self {
            Evaluation::Scores { name, .. } | Evaluation::Sweep { name, .. } => name,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_sweeps_and_garbage_are_told_apart() {
        let s = r#"{"records": 3, "moderate_records": 2, "kind_accuracy": 0.5,
            "blade_accuracy": 1.0, "equivalent_accuracy": 0.5, "extra": 1,
            "confusion": [{"true": "tab", "predicted": "tab", "count": 1}]}"#;
        assert!(matches!(
            Evaluation::parse("a.json", s),
            Ok(Evaluation::Scores { .. })
        ));
        let w = r#"{"holdout": "h", "axes": [{"label": "noise", "points":
            [{"value": 0, "kind_accuracy": 1, "blade_accuracy": 1, "right_correction": 1}]}]}"#;
        assert!(matches!(
            Evaluation::parse("b.json", w),
            Ok(Evaluation::Sweep { .. })
        ));
        let e = Evaluation::parse("c.json", "{\"a\": 1}").unwrap_err();
        assert!(e.to_string().starts_with("c.json: neither"), "{e}");
        let e = Evaluation::parse("d.json", "{\"confusion\": [").unwrap_err();
        assert!(e.to_string().contains("d.json: not evaluate's JSON"), "{e}");
        let bad = s.replace("\"kind_accuracy\": 0.5", "\"kind_accuracy\": 7");
        let e = Evaluation::parse("e.json", &bad).unwrap_err();
        assert!(e.to_string().contains("kind_accuracy"), "{e}");
    }
}
