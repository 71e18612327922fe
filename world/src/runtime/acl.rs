//! The access control of a run for routers the world does not embed:
//! `uavca-world router --tls DIR --scenario S` and `uavca-world acl` (a
//! config for a user's own zenohd). The rules themselves are `common::acl`.

use anyhow::{bail, Result};
use std::path::Path;
use uavca_common::model::scenario::LinkMode;
use uavca_common::proto::acl::{access_control, WorldSeat};
use uavca_common::proto::keys::Keys;
use uavca_common::Scenario;
use uavca_net::{TlsFiles, Who};

fn keys(scenario: &Scenario, run: Option<&str>) -> Result<Keys> {
    Ok(Keys::new(&run.map_or_else(|| Keys::sanitize(&scenario.name), str::to_string))?)
}

/// The `access_control` block of a router that the world joins as a client.
pub fn rules_for(scenario: &Scenario, run: Option<&str>) -> Result<String> {
    let direct = scenario.link.mode == LinkMode::Direct;
    Ok(access_control(&keys(scenario, run)?, &scenario.vehicle_ids(), direct, WorldSeat::Remote))
}

fn json(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

/// A whole zenohd config: router mode, the listen endpoint, TLS only (a
/// `tcp/` endpoint would be refused, not silently left open), mutual TLS with
/// the world's certificate as the router's, scouting off, and the rules.
pub fn zenohd_config(scenario: &Scenario, run: Option<&str>, tls: &Path, listen: &str) -> Result<String> {
    if !listen.starts_with("tls/") {
        bail!("--listen {listen}: expected a tls/HOST:PORT endpoint");
    }
    let files = TlsFiles::in_dir(tls, Who::World);
    files.check()?;
    let path = |p: &Path| json(&p.canonicalize().unwrap_or_else(|_| p.to_path_buf()).display().to_string());
    Ok(format!(
        "// uavca run `{run}`: mutual TLS and per-vehicle access control for zenohd.\n// Start it with: zenohd -c THIS_FILE\n{{\n  \"mode\": \"router\",\n  \"listen\": {{ \"endpoints\": [{listen}] }},\n  \"scouting\": {{ \"multicast\": {{ \"enabled\": false }}, \"gossip\": {{ \"enabled\": false }} }},\n  \"transport\": {{ \"link\": {{\n    \"protocols\": [\"tls\"],\n    \"tls\": {{\n      \"root_ca_certificate\": {ca},\n      \"listen_certificate\": {cert},\n      \"listen_private_key\": {key},\n      \"enable_mtls\": true\n    }}\n  }} }},\n  \"access_control\": {acl}\n}}",
        run = keys(scenario, run)?.run(),
        listen = json(listen),
        ca = path(&files.ca),
        cert = path(&files.certificate),
        key = path(&files.key),
        acl = rules_for(scenario, run)?.replace('\n', "\n  "),
    ))
}
