//! The router's access control for one run (docs/MODEL.md §7, trust): default
//! deny, subjects matched by certificate common name, rules generated per
//! vehicle from the roster. Zenoh filters what crosses each remote session in
//! both directions; the router's own local session (the world, when it embeds
//! the router) is not filtered. So every flow is written twice where it
//! crosses: a put needs `ingress put` from its publisher and `egress put`
//! towards its subscriber, and a declared publisher only sends once the router
//! may declare a matching subscriber to it (`egress declare_subscriber`).

use crate::proto::keys::Keys;

/// The common name on the world's certificate.
pub const WORLD_CN: &str = "uavca-world";

/// The common name on vehicle `id`'s certificate.
pub fn agent_cn(id: u32) -> String {
    format!("uavca-agent-{id}")
}

/// Where the world sits relative to the router that enforces the rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WorldSeat {
    /// The world embeds the router: its session is local and needs no rules.
    Embedded,
    /// The world is a client of a router of its own (`zenohd`, `uavca-world router`).
    Remote,
}

struct Rule {
    id: String,
    ingress: bool,
    messages: &'static [&'static str],
    keys: Vec<String>,
}

fn rule(id: impl Into<String>, ingress: bool, messages: &'static [&'static str], keys: Vec<String>) -> Rule {
    Rule { id: id.into(), ingress, messages, keys }
}

/// What agent `id` may do, and what may reach it.
fn agent_rules(k: &Keys, id: u32, direct: bool) -> Vec<Rule> {
    let mut hears = vec![k.truth(id), k.admission(id), k.control()];
    if direct {
        hears.push(k.state_all());
    }
    let p = format!("agent-{id}");
    vec![
        // Its own state and command (the lockstep reply travels on cmd/<id>), and nothing else.
        rule(format!("{p}-publish"), true, &["put"], vec![k.state(id), k.cmd(id)]),
        rule(format!("{p}-claim"), true, &["liveliness_token"], vec![k.alive_of(id)]),
        rule(format!("{p}-subscribe"), true, &["declare_subscriber"], hears.clone()),
        rule(format!("{p}-receive"), false, &["put"], hears),
        // The world's (and, direct, the other agents') subscriptions, so its publishers send at all.
        rule(format!("{p}-heard"), false, &["declare_subscriber"], vec![k.state_all(), k.cmd_all()]),
    ]
}

/// What every agent may do: find the run and watch the world's presence.
fn agents_rules(k: &Keys) -> Vec<Rule> {
    vec![
        rule("agents-find-run", true, &["query"], vec![k.manifest(), Keys::manifest_any()]),
        rule("agents-manifest", false, &["reply", "declare_queryable"], vec![k.manifest()]),
        rule("agents-watch-world", true, &["declare_liveliness_subscriber", "liveliness_query"], vec![k.world()]),
        rule("agents-world-token", false, &["liveliness_token"], vec![k.world()]),
    ]
}

/// What the world may do as a client of someone else's router.
fn world_rules(k: &Keys) -> Vec<Rule> {
    let speaks = vec![k.truth_all(), k.admission_all(), k.control(), k.state_all()];
    let gathers = vec![k.state_all(), k.cmd_all()];
    vec![
        rule("world-publish", true, &["put"], speaks.clone()),
        rule("world-subscribe", true, &["declare_subscriber"], gathers.clone()),
        rule("world-receive", false, &["put"], gathers),
        rule("world-heard", false, &["declare_subscriber"], speaks),
        rule("world-token", true, &["liveliness_token"], vec![k.world()]),
        rule("world-presence", true, &["declare_liveliness_subscriber", "liveliness_query"], vec![k.alive_all()]),
        rule("world-claims", false, &["liveliness_token"], vec![k.alive_all()]),
        rule("world-manifest", true, &["declare_queryable", "reply"], vec![k.manifest()]),
        rule("world-asked", false, &["query"], vec![k.manifest(), Keys::manifest_any()]),
    ]
}

fn quoted(items: impl IntoIterator<Item = impl AsRef<str>>) -> String {
    let items: Vec<String> = items.into_iter().map(|s| format!("\"{}\"", s.as_ref())).collect();
    format!("[{}]", items.join(", "))
}

fn rule_json(r: &Rule) -> String {
    format!(
        "{{ \"id\": \"{}\", \"permission\": \"allow\", \"flows\": [\"{}\"], \"messages\": {}, \"key_exprs\": {} }}",
        r.id,
        if r.ingress { "ingress" } else { "egress" },
        quoted(r.messages.iter()),
        quoted(&r.keys)
    )
}

/// The `access_control` block (JSON, which zenoh reads as json5) for run `keys`
/// with the cooperative vehicles `ids`.
pub fn access_control(keys: &Keys, ids: &[u32], direct: bool, world: WorldSeat) -> String {
    let mut rules = Vec::new();
    let mut subjects = Vec::new();
    let mut policies = Vec::new();
    let mut policy = |id: String, cns: Vec<String>, these: Vec<Rule>, rules: &mut Vec<String>| {
        subjects.push(format!("{{ \"id\": \"{id}\", \"cert_common_names\": {} }}", quoted(&cns)));
        policies.push(format!(
            "{{ \"id\": \"{id}\", \"subjects\": [\"{id}\"], \"rules\": {} }}",
            quoted(these.iter().map(|r| &r.id))
        ));
        rules.extend(these.iter().map(rule_json));
    };
    for &id in ids {
        policy(format!("agent-{id}"), vec![agent_cn(id)], agent_rules(keys, id, direct), &mut rules);
    }
    policy("agents".into(), ids.iter().map(|&id| agent_cn(id)).collect(), agents_rules(keys), &mut rules);
    if world == WorldSeat::Remote {
        policy("world".into(), vec![WORLD_CN.into()], world_rules(keys), &mut rules);
    }
    format!(
        "{{\n  \"enabled\": true,\n  \"default_permission\": \"deny\",\n  \"rules\": [\n    {}\n  ],\n  \"subjects\": [\n    {}\n  ],\n  \"policies\": [\n    {}\n  ]\n}}",
        rules.join(",\n    "),
        subjects.join(",\n    "),
        policies.join(",\n    ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_agent_may_publish_only_its_own_keys() {
        let k = Keys::new("r").unwrap();
        let acl = access_control(&k, &[0, 1], false, WorldSeat::Embedded);
        assert!(acl.contains(r#""id": "agent-1-publish", "permission": "allow", "flows": ["ingress"], "messages": ["put"], "key_exprs": ["uavca/r/state/1", "uavca/r/cmd/1"]"#), "{acl}");
        assert!(acl.contains(r#"{ "id": "agent-0", "cert_common_names": ["uavca-agent-0"] }"#));
        assert!(acl.contains(r#""default_permission": "deny""#));
        // Relay link: no agent may listen to the raw states of the others.
        assert!(!acl.contains(r#""messages": ["declare_subscriber"], "key_exprs": ["uavca/r/truth/0", "uavca/r/admission/0", "uavca/r/control", "uavca/r/state/*"]"#));
        assert!(!acl.contains("world-publish"), "the embedded world's own session needs no rules");
        let direct = access_control(&k, &[0, 1], true, WorldSeat::Remote);
        assert!(direct.contains(
            r#""key_exprs": ["uavca/r/truth/0", "uavca/r/admission/0", "uavca/r/control", "uavca/r/state/*"]"#
        ));
        assert!(direct.contains(r#"{ "id": "world", "cert_common_names": ["uavca-world"] }"#));
    }

    /// What the rules let `subject` do with `message` in `flow`: every key
    /// expression of every rule of every policy whose subjects include it.
    fn allowed(
        acl: &serde_json::Value,
        subject: &str,
        flow: &str,
        message: &str,
    ) -> std::collections::BTreeSet<String> {
        let rules: std::collections::BTreeMap<&str, &serde_json::Value> =
            acl["rules"].as_array().unwrap().iter().map(|r| (r["id"].as_str().unwrap(), r)).collect();
        let mut out = std::collections::BTreeSet::new();
        for p in acl["policies"].as_array().unwrap() {
            if !p["subjects"].as_array().unwrap().iter().any(|s| s == subject) {
                continue;
            }
            for id in p["rules"].as_array().unwrap() {
                let r = rules[id.as_str().unwrap()];
                assert_eq!(r["permission"], "allow", "only allow rules over a default deny");
                let has = |field: &str, v: &str| r[field].as_array().unwrap().iter().any(|x| x == v);
                if has("flows", flow) && has("messages", message) {
                    out.extend(r["key_exprs"].as_array().unwrap().iter().map(|k| k.as_str().unwrap().to_string()));
                }
            }
        }
        out
    }

    fn set(keys: &[String]) -> std::collections::BTreeSet<String> {
        keys.iter().cloned().collect()
    }

    #[test]
    fn what_each_identity_may_do_is_exactly_its_own_part() {
        let k = Keys::new("r").unwrap();
        for direct in [false, true] {
            let acl: serde_json::Value =
                serde_json::from_str(&access_control(&k, &[0, 1, 7], direct, WorldSeat::Remote)).unwrap();
            assert_eq!(acl["default_permission"], "deny");
            for id in [0u32, 1, 7] {
                let who = format!("agent-{id}");
                let puts = allowed(&acl, &who, "ingress", "put");
                assert_eq!(puts, set(&[k.state(id), k.cmd(id)]), "{who} may publish only its own state and command");
                let subs = allowed(&acl, &who, "ingress", "declare_subscriber");
                let others_states =
                    subs.iter().any(|e| e == &k.state_all() || (e.contains("/state/") && e != &k.state(id)));
                assert_eq!(others_states, direct, "{who} hears the others' states only on a direct link: {subs:?}");
                for other in [0u32, 1, 7].into_iter().filter(|&o| o != id) {
                    assert!(!subs.contains(&k.truth(other)) && !subs.contains(&k.picture(other)), "{who}: {subs:?}");
                    assert!(!puts.contains(&k.truth(other)) && !puts.contains(&k.cmd(other)));
                }
                assert!(!puts.contains(&k.control()), "{who} may not end the run");
            }
            let world = allowed(&acl, "world", "ingress", "put");
            assert!(world.contains(&k.control()), "the world ends the run: {world:?}");
        }
    }
}
