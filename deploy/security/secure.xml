<?xml version="1.0" encoding="UTF-8" ?>
<!-- DDS Security for one LDRN node (docs/security.md). Used together with the loopback
     configuration, e.g.
       LDRN_PKI=/path/to/pki LDRN_NODE=station_base1 \
       CYCLONEDDS_URI="file://$REPO/deploy/dds/loopback.xml,file://$REPO/deploy/security/secure.xml"
     LDRN_PKI: the directory deploy/security/make-pki.sh wrote; LDRN_NODE: the node's name there
     (server, station_<ID>, rover_<ID>); the directory must hold crl.pem (a PKI made before
     make-pki.sh wrote it: run make-pki.sh again on it). Cyclone expands ${...} from the environment. The plugins
     are the Debian runtime's libdds_security_{auth,ac,crypto}.so (package libddsc0debian). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <Security>
      <Authentication>
        <Library path="dds_security_auth" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${LDRN_PKI}/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${LDRN_PKI}/${LDRN_NODE}.pem</IdentityCertificate>
        <PrivateKey>file:${LDRN_PKI}/${LDRN_NODE}.key</PrivateKey>
        <!-- The identity CA's revocation list (make-pki.sh writes it on every run, --revoke NODE
             adds to it): a peer whose certificate it lists fails the handshake. -->
        <CRL>file:${LDRN_PKI}/crl.pem</CRL>
      </Authentication>
      <AccessControl>
        <Library path="dds_security_ac" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${LDRN_PKI}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${LDRN_PKI}/governance.p7s</Governance>
        <Permissions>file:${LDRN_PKI}/permissions_${LDRN_NODE}.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="dds_security_crypto" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
