//! `hockey evaluate`'s input under fuzzing (proptest): whatever the lines are, each non-blank
//! line gets exactly one JSON line back, an answer or an error naming the line, and nothing
//! panics. Cases: 256 per property (`PROPTEST_CASES` overrides). Most generated lines are
//! malformed, so the runs are fast; the well-formed ones run real episodes.

use hockey::evaluate::evaluate_stream;
use hockey::hockey::HockeyTask;
use proptest::prelude::*;
use serde_json::Value;

fn answers(input: &str) -> Vec<Value> {
    let mut task = HockeyTask::embedded().unwrap();
    let mut out = Vec::new();
    evaluate_stream(&mut task, input.as_bytes(), &mut out).unwrap();
    String::from_utf8(out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Numbers a careless optimiser sends: huge, tiny, negative zero, exponents, as JSON text.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-4.0..4.0f64).prop_map(|x| format!("{x}")),
        prop::sample::select(vec![
            "1e308", "-1e308", "1e-320", "-0.0", "0", "3.5e2", "NaN", "Infinity", "null", "\"1\"",
            "true", "[]", "{}",
        ])
        .prop_map(str::to_owned),
    ]
}

/// Request-shaped lines: right or wrong keys, lengths and types.
fn request_line() -> impl Strategy<Value = String> {
    let omega = prop_oneof![
        prop::collection::vec(number(), 0..50).prop_map(|v| format!("[{}]", v.join(","))),
        prop::collection::vec(prop::collection::vec(number(), 12..16), 0..5).prop_map(|v| {
            let strikes: Vec<String> = v.iter().map(|s| format!("[{}]", s.join(","))).collect();
            format!("[{}]", strikes.join(","))
        }),
    ];
    let seed = prop_oneof![
        any::<u64>().prop_map(|s| s.to_string()),
        Just("-1".to_owned()),
        Just("1.5".to_owned()),
        Just("\"7\"".to_owned()),
    ];
    let key = prop::sample::select(vec!["omega", "omegas", "Omega"]);
    let extra = prop::option::of(Just(r#","colour":"red""#));
    (seed, key, omega, extra).prop_map(|(seed, key, omega, extra)| {
        format!(
            r#"{{"seed":{seed},"{key}":{omega}{}}}"#,
            extra.unwrap_or("")
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Arbitrary text, including control characters and invalid JSON.
    #[test]
    fn any_text_gets_one_answer_per_line(lines in prop::collection::vec("[^\n\r]{0,80}", 1..6)) {
        let input = lines.join("\n");
        let expected = lines.iter().filter(|l| !l.trim().is_empty()).count();
        let out = answers(&input);
        prop_assert_eq!(out.len(), expected);
        for answer in &out {
            prop_assert!(answer.get("error").is_some() || answer.get("reward").is_some());
        }
    }

    /// Request-shaped lines: each is answered or refused with an error naming its line.
    #[test]
    fn requests_are_answered_or_refused(lines in prop::collection::vec(request_line(), 1..4)) {
        let out = answers(&lines.join("\n"));
        prop_assert_eq!(out.len(), lines.len());
        for (n, answer) in out.iter().enumerate() {
            if let Some(error) = answer.get("error") {
                prop_assert_eq!(answer["line"].as_u64(), Some(n as u64 + 1));
                prop_assert!(error.as_str().is_some_and(|e| !e.is_empty()));
            } else {
                let reward = answer["reward"].as_f64();
                prop_assert!(reward.is_some_and(f64::is_finite), "{answer}");
            }
        }
    }
}
