//! The protocol's unit tests: reading client lines (non-finite numbers, bit-exact tells, malformed messages).

use super::message::{ClientMsg, TellMsg};
use super::parse::{parse, quote_non_finite};

#[test]
fn non_finite_tokens_are_quoted_outside_strings_only() {
    assert_eq!(
        quote_non_finite(r#"{"a":[NaN,-Infinity,Infinity],"b":"NaN \"Infinity\""}"#),
        r#"{"a":["NaN","-Infinity","Infinity"],"b":"NaN \"Infinity\""}"#
    );
    assert!(matches!(
        quote_non_finite("[1]"),
        std::borrow::Cow::Borrowed(_)
    ));
}

#[test]
fn a_tell_parses_bit_exactly() {
    let x = 0.1f64 + 0.2;
    let line = format!(
        r#"{{"type":"tell","iteration":3,"returns":[{x},-1e-300],"mean_return":-2,"failed":1}}"#
    );
    let ClientMsg::Tell { tell, descriptor } = parse(&line).unwrap() else {
        panic!("not a tell");
    };
    assert_eq!(
        tell,
        TellMsg {
            iteration: 3,
            returns: vec![x, -1e-300],
            mean_return: -2.0,
            failed: 1
        }
    );
    assert!(descriptor.is_none());
}

#[test]
fn each_malformed_message_is_named() {
    let err = |l: &str| format!("{:#}", parse(l).unwrap_err());
    assert!(err("{").contains("not valid JSON"));
    assert!(err("3").contains("not a JSON object"));
    assert!(err(r#"{"type":7}"#).contains("`type` is not a string"));
    assert!(err(r#"{"type":"tel"}"#).contains("unknown message type \"tel\""));
    assert!(err(r#"{"type":"ask","x":1}"#).contains("unknown field `x`"));
    assert!(err(r#"{"type":"tell","returns":[]}"#).contains("no field `iteration`"));
    assert!(
        err(r#"{"type":"tell","iteration":0,"returns":[1],"mean_return":0,"descriptor":[[0]]}"#)
            .contains("`descriptor[0]` is not a point")
    );
    assert!(
        err(r#"{"type":"init","mean":[0],"cov":[[Infinity]],"joints":1,"basis_per_joint":2,"duration_s":1}"#)
            .contains("`cov[0][0]` is inf")
    );
}
