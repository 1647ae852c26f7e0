#!/usr/bin/env bash
# Makes what a secured Foos domain needs (DDS Security: builtin PKI-DH authentication,
# Access-Permissions and AES-GCM-GMAC), with Debian's openssl:
#   OUT/ca.pem, ca.key          one CA for identities and permissions (ECDSA P-256)
#   OUT/governance.p7s          the domain's rules, signed by the CA
#   OUT/<identity>/cert.pem, key.pem, permissions.p7s
#                               per service: its certificate (subject CN=<identity>,
#                               OU=<role>) and what it
#                               may publish and subscribe, signed by the CA
# A process finds its files by its participant name (foos-sim, foos-control.home, ...) under
# FOOS_SECURITY_DIR (services/bus: bus.cpp). Who may write what: docs/threat-model.md.
# Usage: make-certs.sh OUT_DIR [DOMAIN_MAX]   (idempotent: an existing CA is kept)
set -euo pipefail
out=${1:?usage: make-certs.sh OUT_DIR [DOMAIN_MAX]}
domain_max=${2:-232}
mkdir -p "$out"
cd "$out"
days=3650
subject_base="/C=XX/O=Foos"

if [[ ! -f ca.key ]]; then
  openssl ecparam -name prime256v1 -genkey -noout -out ca.key 2>/dev/null
  openssl req -x509 -new -key ca.key -out ca.pem -days $days -subj "$subject_base/CN=Foos CA" \
    -addext "basicConstraints=critical,CA:TRUE" 2>/dev/null
fi

topic() { printf '        <topic>%s</topic>\n' "$@"; }

all="foos/table_state foos/rod_feedback foos/ball foos/camera_frame foos/home/rod_command"
all+=" foos/away/rod_command foos/home/motor_command foos/away/motor_command foos/match"
all+=" foos/sim_control foos/lockstep_ack/referee foos/lockstep_ack/sensor foos/lockstep_ack/player"
all+=" foos/diagnostics"
# identity | role | topics it publishes | topics it subscribes (space-separated; "*" = every
# topic: a permission's topic pattern does not match across a "/"). The role goes in the
# certificate (OU=<role>), signed by the CA: a secured foos-sim takes a registration, an ack or
# a pause only in the role its writer's certificate names (the lockstep roles control, player,
# referee, observer, sensor; docs/threat-model.md), as the agent id only from the CN's owner.
identities=(
  "foos-sim|table|foos/table_state foos/rod_feedback foos/camera_frame foos/diagnostics|foos/home/motor_command foos/away/motor_command foos/sim_control foos/lockstep_ack/referee foos/lockstep_ack/sensor foos/lockstep_ack/player"
  "foos-control.home|control|foos/home/motor_command foos/sim_control foos/diagnostics|foos/rod_feedback foos/home/rod_command foos/sim_control"
  "foos-control.away|control|foos/away/motor_command foos/sim_control foos/diagnostics|foos/rod_feedback foos/away/rod_command foos/sim_control"
  "foos-opponent.home|player|foos/home/rod_command foos/sim_control foos/diagnostics|foos/table_state foos/ball"
  "foos-opponent.away|player|foos/away/rod_command foos/sim_control foos/diagnostics|foos/table_state foos/ball"
  "foos-agent.home|player|foos/home/rod_command foos/sim_control foos/lockstep_ack/player foos/diagnostics|foos/table_state foos/ball"
  "foos-agent.away|player|foos/away/rod_command foos/sim_control foos/lockstep_ack/player foos/diagnostics|foos/table_state foos/ball"
  "foos-starkick|player|foos/home/rod_command foos/sim_control foos/lockstep_ack/player foos/diagnostics|foos/table_state foos/ball"
  "foos-referee|referee|foos/match foos/sim_control foos/lockstep_ack/referee foos/diagnostics|foos/table_state foos/match"
  "foos-vision|sensor|foos/ball foos/sim_control foos/lockstep_ack/sensor foos/diagnostics|foos/camera_frame"
  "foos-recorder|recorder|foos/diagnostics|*"
  "foos-replay|replay|*|foos/diagnostics"
  "foos-observer|observer|foos/diagnostics|*"
  # tests/bench/bench_bus's own processes, so that it measures the secured bus too
  "bench-ping|bench|foos/bench/ping|foos/bench/pong"
  "bench-pong|bench|foos/bench/pong|foos/bench/ping"
  "bench-player.home|player|foos/home/rod_command foos/sim_control|foos/table_state"
  "bench-player.away|player|foos/away/rod_command foos/sim_control|foos/table_state"
)

grants=""
for entry in "${identities[@]}"; do
  IFS='|' read -r name role pubs subs <<<"$entry"
  [[ $pubs == "*" ]] && pubs=$all
  [[ $subs == "*" ]] && subs=$all
  mkdir -p "$name"
  subject="$subject_base/OU=$role/CN=$name"
  # A certificate of another subject (an older layout without the role) is made anew.
  if [[ -f "$name/cert.pem" ]] &&
    [[ $(openssl x509 -in "$name/cert.pem" -noout -subject -nameopt compat) != "subject=$subject" ]]; then
    rm -f "$name/cert.pem"
  fi
  if [[ ! -f "$name/cert.pem" ]]; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$name/key.pem" 2>/dev/null
    openssl req -new -key "$name/key.pem" -out "$name/req.csr" -subj "$subject" 2>/dev/null
    openssl x509 -req -in "$name/req.csr" -CA ca.pem -CAkey ca.key -CAcreateserial \
      -out "$name/cert.pem" -days $days 2>/dev/null
    rm -f "$name/req.csr"
  fi
  # shellcheck disable=SC2086
  grant="    <grant name=\"$name\">
      <subject_name>CN=$name,OU=$role,O=Foos,C=XX</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-12-31T23:59:59</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>$domain_max</max></id_range></domains>
        <publish><topics>
$(topic $pubs)
        </topics></publish>
        <subscribe><topics>
$(topic $subs)
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>"
  cat >"$name/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
$grant
  </permissions>
</dds>
XML
  openssl smime -sign -in "$name/permissions.xml" -text -out "$name/permissions.p7s" \
    -signer ca.pem -inkey ca.key 2>/dev/null
done

# Every topic: only authenticated participants join, reads and writes are checked against the
# permissions, and every sample and its metadata are signed (AES-GMAC), not encrypted.
# Every RTPS message is signed once per receiver (rtps_protection_kind SIGN: an AES-GCM-GMAC
# with the key the two participants agreed in their handshake), instead of each submessage's
# metadata and each payload (metadata/data_protection_kind): the same origin and integrity for
# user data, at 274 instead of 394-414 us for bench_bus's closed loop. Nothing is encrypted.
cat >governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>$domain_max</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>SIGN</discovery_protection_kind>
      <liveliness_protection_kind>SIGN</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.pem -inkey ca.key 2>/dev/null
echo "security files for ${#identities[@]} identities in $out"
