//! `uavca-world certs`: one certificate authority, a certificate for the world
//! and one per vehicle, for mutual TLS. The file names and common names are the
//! interface the access-control rules match: `ca.pem`; `world.pem`/`world.key`
//! (`uavca-world`); `agent-<id>.pem`/`agent-<id>.key` (`uavca-agent-<id>`).

use anyhow::{Context, Result};
use rcgen::{BasicConstraints, Certificate, CertificateParams, DnType, IsCa, KeyPair, KeyUsagePurpose};
use std::io::Write;
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;
use uavca_common::proto::acl::{agent_cn, WORLD_CN};
use uavca_net::{TlsFiles, Who};

/// How long a new certificate is valid unless `--days` says otherwise.
pub const DEFAULT_DAYS: u32 = 365;

/// What `uavca-world certs` writes.
#[derive(Debug, Clone)]
pub struct CertSpec<'a> {
    pub out: &'a Path,
    pub ids: &'a [u32],
    /// Other names the world's host is reached by.
    pub hosts: &'a [String],
    /// Validity from now [days].
    pub days: u32,
    /// Sign the new agents with the CA already in `out` (`--reuse-ca`) instead of refusing it.
    pub reuse_ca: bool,
}

/// Writes `text` into a new file: never over an existing file, never through
/// a symlink (`create_new` is `O_EXCL`), a private key with mode 0600 from its creation.
fn write_new(path: &Path, text: &str, private: bool) -> Result<()> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create_new(true).mode(if private { 0o600 } else { 0o644 });
    let mut f = options.open(path).with_context(|| format!("writing {} (it must not exist yet)", path.display()))?;
    f.write_all(text.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

/// The purposes of a leaf: the world serves (the router agents join) and is a
/// client (of a router it does not embed); an agent is only a client, so its
/// certificate is refused by a TLS client when presented as a server's.
fn leaf_usages(who: Who) -> Vec<rcgen::ExtendedKeyUsagePurpose> {
    use rcgen::ExtendedKeyUsagePurpose::{ClientAuth, ServerAuth};
    match who {
        Who::World => vec![ServerAuth, ClientAuth],
        Who::Agent(_) => vec![ClientAuth],
    }
}

/// Valid from an hour ago (clocks of hosts differ) for `days` days.
fn validity(params: &mut CertificateParams, days: u32) {
    let now = time::OffsetDateTime::now_utc();
    params.not_before = now - time::Duration::hours(1);
    params.not_after = now + time::Duration::days(i64::from(days));
}

fn leaf(
    name: &str,
    who: Who,
    sans: Vec<String>,
    ca: &Certificate,
    ca_key: &KeyPair,
    days: u32,
) -> Result<(Certificate, KeyPair)> {
    let mut params = CertificateParams::new(sans).with_context(|| format!("certificate names for {name}"))?;
    params.distinguished_name.push(DnType::CommonName, name);
    params.key_usages = vec![KeyUsagePurpose::DigitalSignature, KeyUsagePurpose::KeyEncipherment];
    params.extended_key_usages = leaf_usages(who);
    validity(&mut params, days);
    let key = KeyPair::generate().context("generating a key")?;
    let cert = params.signed_by(&key, ca, ca_key).with_context(|| format!("signing the certificate of {name}"))?;
    Ok((cert, key))
}

/// The CA's parameters: the same for a new CA and for one rebuilt from its key.
fn ca_params(days: u32) -> Result<CertificateParams> {
    let mut params = CertificateParams::new(Vec::<String>::new()).context("CA parameters")?;
    params.distinguished_name.push(DnType::CommonName, "uavca-ca");
    params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    validity(&mut params, days);
    Ok(params)
}

/// The CA of `out`: a new one (refusing a folder that has one, unless
/// `reuse_ca`), or, with `reuse_ca`, the one there, from its key. A leaf
/// signed by the rebuilt CA verifies under the `ca.pem` on disk: same name, same key.
fn ca_of(spec: &CertSpec<'_>) -> Result<(Certificate, KeyPair, bool)> {
    let files = TlsFiles::in_dir(spec.out, Who::World);
    let key_path = spec.out.join("ca.key");
    let exists = files.ca.exists() || key_path.exists();
    match (exists, spec.reuse_ca) {
        (true, false) => anyhow::bail!(
            "certs --out {}: a CA is there already (ca.pem); replacing it would stop every certificate it signed from verifying; pass --reuse-ca to sign new agents with it, or give a new folder",
            spec.out.display()
        ),
        (false, true) => anyhow::bail!("certs --out {} --reuse-ca: there is no ca.pem and ca.key to reuse", spec.out.display()),
        (true, true) => {
            let pem = std::fs::read_to_string(&key_path).with_context(|| format!("reading {}", key_path.display()))?;
            let key = KeyPair::from_pem(&pem).with_context(|| format!("{}: not a key", key_path.display()))?;
            let ca = ca_params(spec.days)?.self_signed(&key).context("rebuilding the CA")?;
            Ok((ca, key, false))
        }
        (false, false) => {
            let key = KeyPair::generate().context("generating the CA key")?;
            let ca = ca_params(spec.days)?.self_signed(&key).context("signing the CA")?;
            Ok((ca, key, true))
        }
    }
}

/// Writes a set into `spec.out`: a new CA (its key `ca.key` mode 0600, kept so
/// a fleet can grow with `--reuse-ca`) and the world (names `localhost`,
/// `127.0.0.1` and each of `hosts`), or only new agents under an existing CA;
/// and one agent per id. No file is ever replaced.
pub fn write_certs(spec: &CertSpec<'_>) -> Result<()> {
    std::fs::create_dir_all(spec.out).with_context(|| format!("creating {}", spec.out.display()))?;
    let (ca, ca_key, fresh) = ca_of(spec)?;
    let mut identities: Vec<(String, Vec<String>, Who)> = Vec::new();
    if fresh {
        write_new(&spec.out.join("ca.key"), &ca_key.serialize_pem(), true)?;
        write_new(&TlsFiles::in_dir(spec.out, Who::World).ca, &ca.pem(), false)?;
        let mut sans = vec!["localhost".to_string(), "127.0.0.1".to_string()];
        sans.extend(spec.hosts.iter().cloned());
        identities.push((WORLD_CN.to_string(), sans, Who::World));
    }
    identities.extend(spec.ids.iter().map(|&id| (agent_cn(id), vec!["localhost".to_string()], Who::Agent(id))));
    for (name, sans, who) in identities {
        let files = TlsFiles::in_dir(spec.out, who);
        let (cert, key) = leaf(&name, who, sans, &ca, &ca_key, spec.days)?;
        write_new(&files.key, &key.serialize_pem(), true)?;
        write_new(&files.certificate, &cert.pem(), false)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    /// The DER of an extended key usage OID: serverAuth `...3.1`, clientAuth `...3.2`.
    fn eku(last: u8) -> [u8; 10] {
        [0x06, 0x08, 0x2b, 0x06, 0x01, 0x05, 0x05, 0x07, 0x03, last]
    }

    fn der(path: &Path) -> Vec<u8> {
        let text = std::fs::read_to_string(path).unwrap();
        pem::parse(text).unwrap().into_contents()
    }

    fn has(haystack: &[u8], needle: &[u8]) -> bool {
        haystack.windows(needle.len()).any(|w| w == needle)
    }

    fn spec(out: &Path, ids: &'static [u32], reuse_ca: bool) -> CertSpec<'static> {
        let out: &'static Path = Box::leak(out.to_path_buf().into_boxed_path());
        CertSpec { out, ids, hosts: &[], days: 30, reuse_ca }
    }

    #[test]
    fn agents_may_only_be_clients_and_the_world_both() {
        let dir = tempfile::tempdir().unwrap();
        write_certs(&spec(dir.path(), &[0], false)).unwrap();
        let world = der(&dir.path().join("world.pem"));
        let agent = der(&dir.path().join("agent-0.pem"));
        assert!(has(&world, &eku(1)) && has(&world, &eku(2)), "the world serves and is a client");
        assert!(has(&agent, &eku(2)) && !has(&agent, &eku(1)), "an agent is a client only");
        // Valid for the days asked (UTCTime `YYMMDD...Z` of now + 30 days), not to 4096.
        let end = time::OffsetDateTime::now_utc() + time::Duration::days(30);
        let yymmdd = format!("{:02}{:02}{:02}", end.year() % 100, u8::from(end.month()), end.day());
        assert!(has(&agent, yymmdd.as_bytes()), "no end of validity on {yymmdd}");
        assert!(!has(&agent, b"4096"), "validity runs to 4096");
        for key in ["ca.key", "world.key", "agent-0.key"] {
            let mode = std::fs::metadata(dir.path().join(key)).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o600, "{key}");
        }
    }

    #[test]
    fn a_ca_is_never_replaced_and_a_fleet_grows_under_it() {
        let dir = tempfile::tempdir().unwrap();
        write_certs(&spec(dir.path(), &[0, 1], false)).unwrap();
        let ca = std::fs::read(dir.path().join("ca.pem")).unwrap();
        let e = write_certs(&spec(dir.path(), &[2], false)).unwrap_err().to_string();
        assert!(e.contains("a CA is there already") && e.contains("--reuse-ca"), "{e}");
        write_certs(&spec(dir.path(), &[2], true)).unwrap();
        assert!(dir.path().join("agent-2.pem").is_file());
        assert_eq!(std::fs::read(dir.path().join("ca.pem")).unwrap(), ca, "the CA on disk is the one reused");
        // An agent's files are never written again.
        let e = format!("{:#}", write_certs(&spec(dir.path(), &[1], true)).unwrap_err());
        assert!(e.contains("agent-1.key") && e.contains("must not exist yet"), "{e}");
        let empty = tempfile::tempdir().unwrap();
        assert!(write_certs(&spec(empty.path(), &[0], true)).is_err(), "nothing to reuse");
    }

    #[test]
    fn a_key_is_never_written_through_a_symlink() {
        let dir = tempfile::tempdir().unwrap();
        write_certs(&spec(dir.path(), &[0], false)).unwrap();
        let target = dir.path().join("elsewhere.txt");
        std::fs::write(&target, "untouched").unwrap();
        std::os::unix::fs::symlink(&target, dir.path().join("agent-3.key")).unwrap();
        assert!(write_certs(&spec(dir.path(), &[3], true)).is_err());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "untouched");
    }
}
