//! HTTPS for `--lan`: a self-signed certificate made once (rcgen) and kept beside the event
//! log, its fingerprints (printed, so that a supervisor can check what the browser shows), and
//! the acceptor that runs each connection's handshake (rustls, ring) in
//! [`crate::connections::serve`].

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use base64::Engine;
use rcgen::PublicKeyData;
use sha2::Digest;
use tokio_rustls::rustls::pki_types::pem::PemObject;
use tokio_rustls::rustls::pki_types::{CertificateDer, PrivateKeyDer};

/// Why HTTPS cannot be set up.
#[derive(Debug, thiserror::Error)]
#[error("TLS certificate in {dir}: {reason}")]
pub struct TlsError {
    dir: PathBuf,
    reason: String,
}

/// What identifies the certificate of a server in LAN mode (printed at start).
#[derive(Debug, Clone)]
pub struct TlsInfo {
    /// SHA-256 of the certificate (hex pairs with `:`).
    pub fingerprint: String,
    /// Base64 SHA-256 of its public key (Chromium's `--ignore-certificate-errors-spki-list`).
    pub spki_sha256: String,
}

/// HTTPS for a server bound to `addr` (`pawlink serve --lan`, `pawlink hub --lan`): the
/// certificate kept in `dir`, valid for `localhost` and the bound IP address (the names the Host
/// check lets through), the acceptor for its connections and what identifies it.
pub fn lan_acceptor(dir: &Path, addr: SocketAddr) -> Result<(tokio_rustls::TlsAcceptor, TlsInfo), TlsError> {
    let names = vec!["localhost".to_owned(), addr.ip().to_string()];
    let identity = Identity::load_or_create(dir, &names)?;
    let acceptor = identity.acceptor().map_err(|reason| TlsError { dir: dir.to_owned(), reason })?;
    Ok((acceptor, TlsInfo { fingerprint: identity.fingerprint, spki_sha256: identity.spki_sha256 }))
}

/// The server's certificate and key, and what identifies them.
pub struct Identity {
    cert: CertificateDer<'static>,
    key: PrivateKeyDer<'static>,
    /// SHA-256 of the certificate, hex pairs joined by `:` (what browsers show).
    pub fingerprint: String,
    /// Base64 SHA-256 of the public key (SubjectPublicKeyInfo): what Chromium's
    /// `--ignore-certificate-errors-spki-list` takes, and what survives a re-issue of the
    /// certificate with the same key.
    pub spki_sha256: String,
}

fn fingerprint(der: &[u8]) -> String {
    sha2::Sha256::digest(der).iter().map(|b| format!("{b:02X}")).collect::<Vec<_>>().join(":")
}

impl Identity {
    /// Read `dir/cert.pem` and `dir/key.pem`, or make them (valid for `names`: host names and
    /// IP addresses) when they are not there yet.
    pub fn load_or_create(dir: &Path, names: &[String]) -> Result<Identity, TlsError> {
        let fail = |reason: String| TlsError { dir: dir.to_owned(), reason };
        let (cert_path, key_path) = (dir.join("cert.pem"), dir.join("key.pem"));
        if !cert_path.exists() || !key_path.exists() {
            std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
            let made = rcgen::generate_simple_self_signed(names.to_vec()).map_err(|e| fail(e.to_string()))?;
            write_private(&key_path, &made.signing_key.serialize_pem()).map_err(|e| fail(e.to_string()))?;
            std::fs::write(&cert_path, made.cert.pem()).map_err(|e| fail(e.to_string()))?;
            tracing::info!("made a self-signed certificate in {}", dir.display());
        }
        let key_pem = std::fs::read_to_string(&key_path).map_err(|e| fail(format!("key.pem: {e}")))?;
        let key_pair = rcgen::KeyPair::from_pem(&key_pem).map_err(|e| fail(format!("key.pem: {e}")))?;
        let cert = CertificateDer::from_pem_file(&cert_path).map_err(|e| fail(format!("cert.pem: {e}")))?;
        let key = PrivateKeyDer::from_pem_slice(key_pem.as_bytes()).map_err(|e| fail(format!("key.pem: {e}")))?;
        let spki = sha2::Sha256::digest(key_pair.subject_public_key_info());
        Ok(Identity {
            fingerprint: fingerprint(&cert),
            spki_sha256: base64::engine::general_purpose::STANDARD.encode(spki),
            cert,
            key,
        })
    }

    /// What runs the TLS handshake of each accepted connection.
    pub fn acceptor(&self) -> Result<tokio_rustls::TlsAcceptor, String> {
        Ok(tokio_rustls::TlsAcceptor::from(Arc::new(self.server_config()?)))
    }

    fn server_config(&self) -> Result<tokio_rustls::rustls::ServerConfig, String> {
        // ring rather than aws-lc-rs: no C/CMake build of aws-lc in every CI run. rustls marks
        // it deprecated for want of post-quantum key exchange, which a home network's
        // supervision link can do without for now.
        #[allow(deprecated)]
        let provider = Arc::new(tokio_rustls::rustls::crypto::ring::default_provider());
        let mut config = tokio_rustls::rustls::ServerConfig::builder_with_provider(provider)
            .with_safe_default_protocol_versions()
            .map_err(|e| e.to_string())?
            .with_no_client_auth()
            .with_single_cert(vec![self.cert.clone()], self.key.clone_key())
            .map_err(|e| e.to_string())?;
        config.alpn_protocols = vec![b"http/1.1".to_vec()];
        Ok(config)
    }
}

/// Write a file only its owner can read.
fn write_private(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write;
    use std::os::unix::fs::OpenOptionsExt;
    let mut file = std::fs::OpenOptions::new().write(true).create_new(true).mode(0o600).open(path)?;
    file.write_all(text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_certificate_is_made_once_and_kept() {
        let dir = std::env::temp_dir().join(format!("pawlink-tls-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let names = vec!["localhost".to_owned(), "127.0.0.2".to_owned()];
        let first = Identity::load_or_create(&dir, &names).unwrap();
        let again = Identity::load_or_create(&dir, &names).unwrap();
        assert_eq!(first.fingerprint, again.fingerprint);
        assert_eq!(first.spki_sha256, again.spki_sha256);
        assert_eq!(first.fingerprint.split(':').count(), 32);
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(dir.join("key.pem")).unwrap().permissions().mode();
        assert_eq!(mode & 0o077, 0, "the key is private");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
