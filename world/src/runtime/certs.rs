//! `uavca-world certs`: one certificate authority, a certificate for the world
//! and one per vehicle, for mutual TLS. The file names and common names are the
//! interface the access-control rules match: `ca.pem`; `world.pem`/`world.key`
//! (`uavca-world`); `agent-<id>.pem`/`agent-<id>.key` (`uavca-agent-<id>`).

use anyhow::{Context, Result};
use rcgen::{BasicConstraints, Certificate, CertificateParams, DnType, IsCa, KeyPair, KeyUsagePurpose};
use std::io::Write;
use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
use std::path::Path;
use uavca_common::proto::acl::{agent_cn, WORLD_CN};
use uavca_net::{TlsFiles, Who};

fn write_file(path: &Path, text: &str, private: bool) -> Result<()> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true).mode(if private { 0o600 } else { 0o644 });
    let mut f = options.open(path).with_context(|| format!("writing {}", path.display()))?;
    // `mode` applies only to a new file: an existing key keeps no looser permissions.
    let mode = if private { 0o600 } else { 0o644 };
    f.set_permissions(std::fs::Permissions::from_mode(mode))
        .with_context(|| format!("restricting {}", path.display()))?;
    f.write_all(text.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

fn leaf(name: &str, sans: Vec<String>, ca: &Certificate, ca_key: &KeyPair) -> Result<(Certificate, KeyPair)> {
    let mut params = CertificateParams::new(sans).with_context(|| format!("certificate names for {name}"))?;
    params.distinguished_name.push(DnType::CommonName, name);
    params.key_usages = vec![KeyUsagePurpose::DigitalSignature, KeyUsagePurpose::KeyEncipherment];
    params.extended_key_usages =
        vec![rcgen::ExtendedKeyUsagePurpose::ServerAuth, rcgen::ExtendedKeyUsagePurpose::ClientAuth];
    let key = KeyPair::generate().context("generating a key")?;
    let cert = params.signed_by(&key, ca, ca_key).with_context(|| format!("signing the certificate of {name}"))?;
    Ok((cert, key))
}

/// Writes a fresh set into `out`: the CA, the world (names `localhost`,
/// `127.0.0.1` and each of `hosts`), and one agent per id. Keys are mode 0600.
pub fn write_certs(out: &Path, ids: &[u32], hosts: &[String]) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut params = CertificateParams::new(Vec::<String>::new()).context("CA parameters")?;
    params.distinguished_name.push(DnType::CommonName, "uavca-ca");
    params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    let ca_key = KeyPair::generate().context("generating the CA key")?;
    let ca = params.self_signed(&ca_key).context("signing the CA")?;
    write_file(&TlsFiles::in_dir(out, Who::World).ca, &ca.pem(), false)?;
    let mut sans = vec!["localhost".to_string(), "127.0.0.1".to_string()];
    sans.extend(hosts.iter().cloned());
    let identities = std::iter::once((WORLD_CN.to_string(), sans, Who::World))
        .chain(ids.iter().map(|&id| (agent_cn(id), vec!["localhost".to_string()], Who::Agent(id))));
    for (name, sans, who) in identities {
        let files = TlsFiles::in_dir(out, who);
        let (cert, key) = leaf(&name, sans, &ca, &ca_key)?;
        write_file(&files.certificate, &cert.pem(), false)?;
        write_file(&files.key, &key.serialize_pem(), true)?;
    }
    Ok(())
}
