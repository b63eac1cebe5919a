#!/usr/bin/env python3
"""Checks docker/compose.yaml and what tools/compose.py makes of it, without containers:

* vehicle and dock share no network but WiFi (a shared cable would let them talk under
  water), and the world is on no WiFi;
* every host's Cyclone configuration (tools/compose.py configs, from
  config/dds/vehicle-dock.xml) pins exactly its own addresses, lists as peers only
  addresses of hosts it shares a network with (and on that network), keeps multicast off
  and the template's other settings;
* a key tools/compose.py does not understand, an unset ${VAR}, a service on a missing
  network are refused with the file and the key.

  check_compose.py SOURCE_DIR
"""
import ipaddress
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import yaml

NS = {"c": "https://cdds.io/config"}
problems = []


def check(cond, what):
    if not cond:
        problems.append(what)


def compose_py(src, *args, env=None):
    return subprocess.run([sys.executable, os.path.join(src, "tools", "compose.py"), *args], capture_output=True,
                          text=True, env=env)


def main(src):
    path = os.path.join(src, "docker", "compose.yaml")
    doc = yaml.safe_load(open(path))
    nets = {n: ipaddress.ip_network(d["ipam"]["config"][0]["subnet"]) for n, d in doc["networks"].items()}
    svcs = {s: {n: a["ipv4_address"] for n, a in d["networks"].items()} for s, d in doc["services"].items()}
    for s in ("world", "vehicle", "dock", "operator", "intruder"):
        check(s in svcs, f"compose.yaml: no service {s}")
    shared = set(svcs["vehicle"]) & set(svcs["dock"])
    check(shared == {"wifi"}, f"vehicle and dock share {sorted(shared)}, not only wifi")
    check("wifi" not in svcs["world"], "the world is on the WiFi")
    check(set(svcs["operator"]) == {"wifi"}, "the operator is on more than the WiFi")
    for s, addrs in svcs.items():
        for n, a in addrs.items():
            check(ipaddress.ip_address(a) in nets[n], f"{s}: {a} is not in {n}'s {nets[n]}")
    for n, d in doc["networks"].items():
        check(d.get("internal") is True, f"network {n} is not internal (nothing may leave the test)")

    with tempfile.TemporaryDirectory() as run:
        env = dict(os.environ, SYSTEST_RUN=run, DOCK_DEPTH="2.5", LAST_KNOWN_DOCK="[0, 0, 2.5]", DOCK_SET_DEPTH="2.5")
        r = compose_py(src, "configs", path, run, os.path.join(src, "config", "dds", "vehicle-dock.xml"), env=env)
        check(r.returncode == 0, f"compose.py configs failed: {r.stderr}")
        for s, addrs in svcs.items():
            f = os.path.join(run, s, "dds.xml")
            if not os.path.exists(f):
                problems.append(f"no {f}")
                continue
            dom = ET.parse(f).getroot().find("c:Domain", NS)
            ifs = [e.get("address") for e in dom.findall("c:General/c:Interfaces/c:NetworkInterface", NS)]
            check(ifs == list(addrs.values()), f"{s}: interfaces {ifs}, not {list(addrs.values())}")
            check(dom.findtext("c:General/c:AllowMulticast", namespaces=NS) == "false", f"{s}: multicast not off")
            check(dom.find("c:General/c:MaxMessageSize", NS) is not None, f"{s}: the template's settings are lost")
            peers = [e.get("address") for e in dom.findall("c:Discovery/c:Peers/c:Peer", NS)]
            allowed = set(addrs.values())
            for o, oaddrs in svcs.items():
                if o != s:
                    allowed |= {a for n, a in oaddrs.items() if n in addrs}
            check(set(peers) == allowed, f"{s}: peers {sorted(peers)}, expected {sorted(allowed)}")
        # The vehicle never names the dock's cable address, nor the dock the vehicle's.
        v = open(os.path.join(run, "vehicle", "dds.xml")).read()
        check(svcs["dock"]["cable_dock"] not in v, "the vehicle's configuration names the dock's cable address")

        # Refusals, naming the file and the key.
        bad = os.path.join(run, "bad.yaml")
        def refused(text, needle):
            open(bad, "w").write(text)
            r = compose_py(src, "configs", bad, run, os.path.join(src, "config", "dds", "vehicle-dock.xml"), env=env)
            check(r.returncode == 1 and needle in r.stderr, f"not refused with '{needle}': rc={r.returncode} {r.stderr!r}")
        base = {"name": "t", "networks": {"n": {"internal": True, "ipam": {"config": [{"subnet": "10.9.0.0/24"}]}}},
                "services": {"a": {"image": "i", "networks": {"n": {"ipv4_address": "10.9.0.2"}}}}}
        d = yaml.safe_load(yaml.safe_dump(base)); d["services"]["a"]["privileged"] = True
        refused(yaml.safe_dump(d), "services.a.privileged: not understood")
        d = yaml.safe_load(yaml.safe_dump(base)); d["services"]["a"]["networks"] = {"m": {"ipv4_address": "10.9.0.2"}}
        refused(yaml.safe_dump(d), "services.a.networks.m: no such network")
        d = yaml.safe_load(yaml.safe_dump(base)); d["services"]["a"]["command"] = ["${SYSTEST_NO_SUCH_VAR}"]
        refused(yaml.safe_dump(d), "${SYSTEST_NO_SUCH_VAR} is not set")
        refused("services: [", "bad.yaml")

    for p in problems:
        print(f"compose: {p}")
    print(f"compose: {len(svcs)} host(s), {len(nets)} network(s), {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
