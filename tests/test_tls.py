"""Mutual TLS on loopback with certificates made here (a CA, the server's, a client's, and a
stranger's from another CA): the right certificate steps; a client with the wrong one, or none,
cannot reach the server; non-loopback endpoints need TLS or the insecure flag."""

import datetime
import ipaddress
import json

import numpy as np
import pytest
import zenoh
from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import NameOID

from conftest import ROOT
from kinecorr_client import KinecorrTimeout, LocalServer, Session, Tls


def _name(cn: str) -> x509.Name:
    return x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, cn)])


def _write(folder, stem, cert, key):
    (folder / f"{stem}.pem").write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    (folder / f"{stem}.key").write_bytes(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()))


def _ca(folder, stem):
    key = ec.generate_private_key(ec.SECP256R1())
    now = datetime.datetime.now(datetime.UTC)
    cert = (
        x509.CertificateBuilder()
        .subject_name(_name(stem))
        .issuer_name(_name(stem))
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(days=1))
        .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
        .add_extension(x509.KeyUsage(True, False, False, False, False, True, True, False, False), critical=True)
        .sign(key, hashes.SHA256())
    )
    _write(folder, stem, cert, key)
    return cert, key


def _leaf(folder, stem, ca, server: bool):
    ca_cert, ca_key = ca
    key = ec.generate_private_key(ec.SECP256R1())
    now = datetime.datetime.now(datetime.UTC)
    usage = x509.oid.ExtendedKeyUsageOID.SERVER_AUTH if server else x509.oid.ExtendedKeyUsageOID.CLIENT_AUTH
    builder = (
        x509.CertificateBuilder()
        .subject_name(_name(stem))
        .issuer_name(ca_cert.subject)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(days=1))
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(x509.ExtendedKeyUsage([usage]), critical=False)
        .add_extension(x509.SubjectAlternativeName([x509.DNSName("localhost"), x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]), critical=False)
    )
    _write(folder, stem, builder.sign(ca_key, hashes.SHA256()), key)


@pytest.fixture(scope="module")
def pki(tmp_path_factory):
    d = tmp_path_factory.mktemp("pki")
    ca = _ca(d, "ca")
    _leaf(d, "server", ca, server=True)
    _leaf(d, "client", ca, server=False)
    _leaf(d, "trainer", ca, server=False)
    _leaf(d, "stranger", _ca(d, "other_ca"), server=False)
    return d


def tls(d, who: str, ca: str = "ca") -> Tls:
    return Tls(ca=str(d / f"{ca}.pem"), cert=str(d / f"{who}.pem"), key=str(d / f"{who}.key"))


def test_the_right_certificate_steps_and_a_wrong_or_missing_one_cannot(kinecorr_bin, pki):
    with LocalServer(cwd=str(ROOT), tls=tls(pki, "server")) as server:
        assert server.endpoint.startswith("tls/127.0.0.1:")
        s = Session(server.endpoint, 2, seed=1, tls=tls(pki, "client"), timeout=10.0)
        out = s.step(np.zeros((2, 19), np.float32))
        assert out["observation"].shape == (2, 141) and (out["reward"] > 0).all()
        s.close()
        # Trusting another CA: the client refuses the server's certificate.
        with pytest.raises(KinecorrTimeout):
            Session(server.endpoint, 1, tls=tls(pki, "stranger", ca="other_ca"), timeout=3.0)
        # Trusting the server, but with a certificate from another CA: the server refuses it.
        with pytest.raises(KinecorrTimeout):
            Session(server.endpoint, 1, tls=tls(pki, "stranger"), timeout=3.0)
        # TLS trusting the server but with no client certificate at all: refused (mutual TLS).
        conf = zenoh.Config()
        conf.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(str(pki / "ca.pem")))
        conf.insert_json5("mode", '"client"')
        conf.insert_json5("connect/endpoints", json.dumps([server.endpoint]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        with pytest.raises(zenoh.ZError):
            zenoh.open(conf).close()
        # No TLS at all: the client says what it needs.
        with pytest.raises(ValueError, match="TLS endpoint"):
            Session(server.endpoint, 1, timeout=3.0)
        # Plain TCP to the TLS port: nothing answers.
        with pytest.raises(KinecorrTimeout):
            Session(server.endpoint.replace("tls/", "tcp/"), 1, timeout=3.0)
        # The server goes on serving the right client.
        s = Session(server.endpoint, 1, seed=2, tls=tls(pki, "client"), timeout=10.0)
        s.step(np.zeros((1, 19), np.float32))
        s.close()


def test_a_fresh_sessions_first_step_is_answered(kinecorr_bin, pki):
    # A new Zenoh querier's queries can have no route for a moment after its declaration (its
    # interest in the server's queryables answered, the queryable not yet known): over TLS the
    # first step of about 1 in 1,000 fresh sessions went unanswered at once. A session now waits
    # for its querier to match the server's queryable before it returns.
    zero = np.zeros((1, 19), np.float32)
    with LocalServer(cwd=str(ROOT), tls=tls(pki, "server")) as server:
        for i in range(300):
            s = Session(server.endpoint, 1, seed=i, tls=tls(pki, "client"), timeout=5.0)
            assert s._querier.matching_status.matching, f"session {i}: its querier matches no server"
            s.step(zero)
            s.close()


def test_beyond_loopback_needs_tls_or_the_insecure_flag(run, pki):
    r = run("serve", "--listen", "tcp/0.0.0.0:1")
    assert r.returncode == 1 and "tls/ endpoint" in r.stderr and "--insecure-network" in r.stderr, r.stderr
    r = run("serve", "--listen", "tls/127.0.0.1:1")
    assert r.returncode == 1 and "--tls-ca" in r.stderr, r.stderr
    r = run("router", "--listen", "tls/127.0.0.1:1", "--tls-ca", str(pki / "ca.pem"))
    assert r.returncode == 1 and "go together" in r.stderr, r.stderr
    r = run(
        "serve", "--listen", "tls/127.0.0.1:1", "--tls-ca", str(pki / "none.pem"), "--tls-cert", str(pki / "server.pem"), "--tls-key", str(pki / "server.key")
    )
    assert r.returncode == 1 and "none.pem: no such file" in r.stderr, r.stderr


ACL = """{
  access_control: {
    enabled: true,
    default_permission: "deny",
    rules: [{
      id: "kinecorr",
      messages: ["put", "delete", "declare_subscriber", "query", "reply", "declare_queryable",
                 "liveliness_token", "liveliness_query", "declare_liveliness_subscriber"],
      flows: ["ingress", "egress"],
      permission: "allow",
      key_exprs: ["kinecorr/**"],
    }],
    subjects: [{ id: "trainers", cert_common_names: ["trainer"] }],
    policies: [{ rules: ["kinecorr"], subjects: ["trainers"] }],
  },
}
"""


def test_access_control_lets_only_named_certificates_use_the_server(kinecorr_bin, pki, tmp_path):
    """Zenoh's access control from a config file (`--zenoh-config`): of two clients with
    certificates from the same CA, the one whose common name the rules allow steps; the other
    reaches the server but may not query it."""
    acl = tmp_path / "acl.json5"
    acl.write_text(ACL)
    with LocalServer("--zenoh-config", str(acl), cwd=str(ROOT), tls=tls(pki, "server")) as server:
        s = Session(server.endpoint, 1, seed=1, tls=tls(pki, "trainer"), timeout=5.0)
        s.step(np.zeros((1, 19), np.float32))
        s.close()
        with pytest.raises(KinecorrTimeout):
            Session(server.endpoint, 1, tls=tls(pki, "client"), timeout=3.0, open_timeout=3.0)


def test_a_bad_zenoh_config_file_is_a_clear_error(run, tmp_path):
    bad = tmp_path / "bad.json5"
    bad.write_text("{ access_control: { enabled: maybe } }")
    r = run("serve", "--zenoh-config", str(bad))
    assert r.returncode == 1 and "--zenoh-config" in r.stderr and "bad.json5" in r.stderr, r.stderr
