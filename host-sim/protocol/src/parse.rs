//! The client's messages from a JSON line, every field checked: a hand-written reading over
//! `serde_json::Value`, so that a refusal names the field and what is wrong with it.
//!
//! **May use:** [`super::message`], `serde_json`.

use super::message::{ClientMsg, InitMsg, TellMsg};
use anyhow::{Context, Result, bail, ensure};
use reprise_files::io::base64;
use reprise_files::io::skill_shapes::Shape;
use serde_json::{Map, Value};

/// Bare `NaN`, `Infinity` and `-Infinity` (which Python's `json` writes) outside strings become the
/// strings `"NaN"`, … so that the line parses and the value is refused by name, not as bad JSON.
pub(super) fn quote_non_finite(line: &str) -> std::borrow::Cow<'_, str> {
    if !(line.contains("NaN") || line.contains("Infinity")) {
        return std::borrow::Cow::Borrowed(line);
    }
    let mut out = String::with_capacity(line.len() + 16);
    let (mut in_string, mut escaped) = (false, false);
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        if in_string {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
        } else if let Some(token) = ["-Infinity", "Infinity", "NaN"]
            .into_iter()
            .find(|t| rest.starts_with(t))
        {
            out.push('"');
            out.push_str(token);
            out.push('"');
            rest = &rest[token.len()..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    std::borrow::Cow::Owned(out)
}

fn number(v: &Value, what: &str) -> Result<f64> {
    match v {
        Value::Number(n) => n
            .as_f64()
            .with_context(|| format!("`{what}` is not a number")),
        Value::String(s) if s == "NaN" => Ok(f64::NAN),
        Value::String(s) if s == "Infinity" => Ok(f64::INFINITY),
        Value::String(s) if s == "-Infinity" => Ok(f64::NEG_INFINITY),
        _ => bail!("`{what}` is not a number"),
    }
}

fn finite(v: &Value, what: &str) -> Result<f64> {
    let x = number(v, what)?;
    ensure!(x.is_finite(), "`{what}` is {x}");
    Ok(x)
}

fn count(v: &Value, what: &str) -> Result<usize> {
    v.as_u64()
        .and_then(|n| usize::try_from(n).ok())
        .with_context(|| format!("`{what}` is not a non-negative integer"))
}

fn array<'a>(v: &'a Value, what: &str) -> Result<&'a Vec<Value>> {
    v.as_array()
        .with_context(|| format!("`{what}` is not an array"))
}

fn field<'a>(m: &'a Map<String, Value>, kind: &str, name: &str) -> Result<&'a Value> {
    m.get(name)
        .with_context(|| format!("{kind} has no field `{name}`"))
}

fn only_fields(m: &Map<String, Value>, kind: &str, allowed: &[&str]) -> Result<()> {
    for k in m.keys() {
        ensure!(
            k == "type" || allowed.contains(&k.as_str()),
            "{kind} has an unknown field `{k}` (it takes {})",
            if allowed.is_empty() {
                "none".to_string()
            } else {
                allowed.join(", ")
            }
        );
    }
    Ok(())
}

fn points(v: &Value, what: &str) -> Result<Vec<[f64; 2]>> {
    array(v, what)?
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let xy = array(p, &format!("{what}[{i}]"))?;
            ensure!(xy.len() == 2, "`{what}[{i}]` is not a point [x, y]");
            Ok([
                finite(&xy[0], &format!("{what}[{i}][0]"))?,
                finite(&xy[1], &format!("{what}[{i}][1]"))?,
            ])
        })
        .collect()
}

/// Parse one line of the client.
pub(super) fn parse(line: &str) -> Result<ClientMsg> {
    let text = quote_non_finite(line);
    let v: Value = serde_json::from_str(&text).context("the line is not valid JSON")?;
    let m = v
        .as_object()
        .context("the line is not a JSON object {\"type\": ...}")?;
    let kind = m
        .get("type")
        .context("the message has no field `type`")?
        .as_str()
        .context("field `type` is not a string")?;
    match kind {
        "ask" => {
            only_fields(m, "ask", &[])?;
            Ok(ClientMsg::Ask)
        }
        "stop" => {
            only_fields(m, "stop", &[])?;
            Ok(ClientMsg::Stop)
        }
        "tell" => parse_tell(m),
        "init" => parse_init(m),
        other => bail!("unknown message type {other:?} (a client sends init, ask, tell or stop)"),
    }
}

/// A `tell`: the iteration, the returns (numbers or base64), their mean's return, failures and
/// an optional descriptor.
fn parse_tell(m: &Map<String, Value>) -> Result<ClientMsg> {
    only_fields(
        m,
        "tell",
        &[
            "iteration",
            "returns",
            "mean_return",
            "failed",
            "descriptor",
        ],
    )?;
    let returns = match field(m, "tell", "returns")? {
        Value::String(b) => base64::decode_f64(b).context("`returns`")?,
        r => array(r, "returns")?
            .iter()
            .enumerate()
            .map(|(i, r)| number(r, &format!("returns[{i}]")))
            .collect::<Result<Vec<f64>>>()?,
    };
    let tell = TellMsg {
        iteration: count(field(m, "tell", "iteration")?, "iteration")?,
        returns,
        mean_return: number(field(m, "tell", "mean_return")?, "mean_return")?,
        failed: m.get("failed").map_or(Ok(0), |f| count(f, "failed"))?,
    };
    let descriptor = m
        .get("descriptor")
        .map(|d| points(d, "descriptor"))
        .transpose()?;
    Ok(ClientMsg::Tell { tell, descriptor })
}

/// An `init`: the initial mean and covariance, and the skill's shape.
fn parse_init(m: &Map<String, Value>) -> Result<ClientMsg> {
    only_fields(
        m,
        "init",
        &[
            "mean",
            "cov",
            "joints",
            "basis_per_joint",
            "duration_s",
            "basis_width",
            "obs_var",
        ],
    )?;
    let mean = array(field(m, "init", "mean")?, "mean")?
        .iter()
        .enumerate()
        .map(|(i, x)| finite(x, &format!("mean[{i}]")))
        .collect::<Result<Vec<f64>>>()?;
    let cov = array(field(m, "init", "cov")?, "cov")?
        .iter()
        .enumerate()
        .map(|(r, row)| {
            array(row, &format!("cov[{r}]"))?
                .iter()
                .enumerate()
                .map(|(c, x)| finite(x, &format!("cov[{r}][{c}]")))
                .collect::<Result<Vec<f64>>>()
        })
        .collect::<Result<Vec<Vec<f64>>>>()?;
    let joints = count(field(m, "init", "joints")?, "joints")?;
    let basis = count(field(m, "init", "basis_per_joint")?, "basis_per_joint")?;
    let duration = number(field(m, "init", "duration_s")?, "duration_s")?;
    let obs_var = m.get("obs_var").map_or(Ok(0.0), |v| number(v, "obs_var"))?;
    let mut shape = Shape::with_default_width(joints, basis, duration, obs_var);
    if let Some(w) = m.get("basis_width") {
        shape.basis_width = number(w, "basis_width")?;
    }
    Ok(ClientMsg::Init(InitMsg { mean, cov, shape }))
}
