#!/usr/bin/env python3
"""Runs docker/compose.yaml's hosts for the system test (tools/systest.sh).

  tools/compose.py configs COMPOSE RUN_DIR TEMPLATE   per-host Cyclone configurations
  tools/compose.py up COMPOSE                          networks, containers, host routes
  tools/compose.py down COMPOSE                        remove them
  tools/compose.py link COMPOSE SERVICE NETWORK up|down
                                                       plug or unplug one host from one network
  tools/compose.py name COMPOSE SERVICE                the service's container name

With podman (Debian 12's podman-compose 1.0.3 ignores static addresses and subnets, which
the per-host DDS peers need) the file's networks and services are created here with plain
`podman network create` / `podman run`; with docker, `docker compose` does it. Only what
docker/compose.yaml uses is understood (networks with internal, driver_opts.mtu and one
ipam subnet; services with image, hostname, networks with ipv4_address, environment,
volumes, entrypoint, command); anything else is refused, naming the key. ${VAR} is taken
from the environment and an unset one is an error. Needs root (nsenter, ip).
"""
import json
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import yaml

NS = "https://cdds.io/config"
SERVICE_KEYS = {"image", "hostname", "networks", "environment", "volumes", "entrypoint", "command"}
NETWORK_KEYS = {"internal", "driver_opts", "ipam"}


class ComposeError(Exception):
    pass


def expand(value, where, strict):
    """${VAR} from the environment, recursively through lists and maps (not strict: an
    unset one is left as it is, for commands that only name containers)."""
    if isinstance(value, str):
        def sub(m):
            name = m.group(1)
            if name not in os.environ:
                if not strict:
                    return m.group(0)
                raise ComposeError(f"{where}: ${{{name}}} is not set in the environment")
            return os.environ[name]
        return re.sub(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}", sub, value)
    if isinstance(value, list):
        return [expand(v, f"{where}[{i}]", strict) for i, v in enumerate(value)]
    if isinstance(value, dict):
        return {k: expand(v, f"{where}.{k}", strict) for k, v in value.items()}
    return value


class Compose:
    def __init__(self, path, strict=True):
        self.path = path
        try:
            with open(path) as f:
                doc = yaml.safe_load(f)
        except (OSError, yaml.YAMLError) as e:
            raise ComposeError(f"{path}: {e}")
        if not isinstance(doc, dict) or "services" not in doc or "networks" not in doc:
            raise ComposeError(f"{path}: needs 'name', 'networks' and 'services'")
        doc = {k: v for k, v in doc.items() if not str(k).startswith("x-")}  # anchors only
        doc = expand(doc, path, strict)
        self.project = doc.get("name") or "dockline"
        self.networks = {}
        for net, d in (doc["networks"] or {}).items():
            d = d or {}
            for k in d:
                if k not in NETWORK_KEYS:
                    raise ComposeError(f"{path}: networks.{net}.{k}: not understood by tools/compose.py")
            if len(net) > 15 or not re.fullmatch(r"[a-z][a-z0-9_]*", net):
                raise ComposeError(f"{path}: networks.{net}: the name is the containers' interface name: "
                                   "at most 15 of a-z, 0-9, _")
            subnets = [c.get("subnet") for c in (d.get("ipam") or {}).get("config", [])]
            if len(subnets) != 1 or not subnets[0]:
                raise ComposeError(f"{path}: networks.{net}: needs exactly one ipam subnet")
            self.networks[net] = {"internal": bool(d.get("internal")), "subnet": subnets[0],
                                  "mtu": str((d.get("driver_opts") or {}).get("mtu", ""))}
        self.services = {}
        for svc, d in doc["services"].items():
            for k in d:
                if k not in SERVICE_KEYS:
                    raise ComposeError(f"{path}: services.{svc}.{k}: not understood by tools/compose.py")
            nets = d.get("networks") or {}
            if not isinstance(nets, dict) or not nets:
                raise ComposeError(f"{path}: services.{svc}.networks: a map of network: {{ipv4_address: A}}")
            addrs = {}
            for net, nd in nets.items():
                if net not in self.networks:
                    raise ComposeError(f"{path}: services.{svc}.networks.{net}: no such network")
                a = (nd or {}).get("ipv4_address")
                if not a:
                    raise ComposeError(f"{path}: services.{svc}.networks.{net}: needs an ipv4_address")
                addrs[net] = a
            self.services[svc] = {
                "image": d.get("image"), "hostname": d.get("hostname", svc), "addrs": addrs,
                "environment": {k: str(v) for k, v in (d.get("environment") or {}).items()},
                "volumes": d.get("volumes") or [], "entrypoint": d.get("entrypoint"),
                "command": d.get("command") or [],
            }

    def container(self, svc, engine):
        if svc not in self.services:
            raise ComposeError(f"{self.path}: no service '{svc}'")
        return f"{self.project}-{svc}" if engine == "podman" else f"{self.project}-{svc}-1"

    def neighbours(self, svc):
        """(other service, shared network) for every other service on one of svc's networks."""
        mine = self.services[svc]["addrs"]
        for other, o in self.services.items():
            if other == svc:
                continue
            shared = [n for n in mine if n in o["addrs"]]
            if shared:
                yield other, shared[0]


def engine():
    if shutil.which("podman"):
        return "podman"
    if shutil.which("docker"):
        return "docker"
    raise ComposeError("neither podman nor docker is installed")


def run(argv, check=True):
    r = subprocess.run(argv, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise ComposeError(f"{' '.join(argv)}: exit {r.returncode}: {(r.stderr or r.stdout).strip()}")
    return r


def configs(c, run_dir, template):
    """run_dir/<service>/dds.xml: the template with the host's interfaces and peers."""
    ET.register_namespace("", NS)
    for svc, s in c.services.items():
        try:
            tree = ET.parse(template)
        except (OSError, ET.ParseError) as e:
            raise ComposeError(f"{template}: {e}")
        domain = tree.getroot().find(f"{{{NS}}}Domain")
        general = domain.find(f"{{{NS}}}General") if domain is not None else None
        discovery = domain.find(f"{{{NS}}}Discovery") if domain is not None else None
        if general is None or discovery is None:
            raise ComposeError(f"{template}: needs Domain/General and Domain/Discovery")
        ifs = general.find(f"{{{NS}}}Interfaces")
        peers = discovery.find(f"{{{NS}}}Peers")
        if ifs is None or peers is None:
            raise ComposeError(f"{template}: needs General/Interfaces and Discovery/Peers")
        for e in list(ifs):
            ifs.remove(e)
        for e in list(peers):
            peers.remove(e)
        for addr in s["addrs"].values():
            ET.SubElement(ifs, f"{{{NS}}}NetworkInterface", {"address": addr})
        listed = list(s["addrs"].values())
        for other, _ in c.neighbours(svc):
            for net, addr in c.services[other]["addrs"].items():
                if net in s["addrs"] and addr not in listed:
                    listed.append(addr)
        for addr in listed:
            ET.SubElement(peers, f"{{{NS}}}Peer", {"address": addr})
        out = os.path.join(run_dir, svc)
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "dds.xml"), "wb") as f:
            f.write(f"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- {svc}: made by tools/compose.py from {template} -->\n".encode())
            tree.write(f, encoding="utf-8", xml_declaration=False)
        print(f"compose: {svc}: interfaces {', '.join(s['addrs'].values())}; peers {', '.join(listed)}")


def pid_of(c, svc, eng):
    name = c.container(svc, eng)
    pid = run([eng, "inspect", "-f", "{{.State.Pid}}", name]).stdout.strip()
    if pid in ("", "0"):
        logs = run([eng, "logs", "--tail", "5", name], check=False)
        raise ComposeError(f"{svc} ({name}) is not running; its last words:\n{(logs.stdout + logs.stderr).strip()}")
    return pid


def ifname(c, svc, net):
    """The container's interface on `net` is named after the network (podman's
    interface_name; the order of eth<i> is not the order of the file)."""
    if net not in c.services[svc]["addrs"]:
        raise ComposeError(f"{c.path}: service {svc} is not on network {net}")
    return net


def routes(c, svc, eng):
    """Host routes for the neighbours' other addresses over the shared network; no forwarding."""
    pid = pid_of(c, svc, eng)
    ns = ["nsenter", "-t", pid, "-n"]
    run(ns + ["sysctl", "-q", "-w", "net.ipv4.ip_forward=0"])
    # The interfaces must carry the addresses of compose.yaml in its order (eth0 first).
    have = run(ns + ["ip", "-4", "-o", "addr", "show"]).stdout
    for net, addr in c.services[svc]["addrs"].items():
        dev = ifname(c, svc, net)
        if not re.search(rf"\b{dev}\s+inet {re.escape(addr)}/", have):
            raise ComposeError(f"{svc}: {dev} does not carry {addr} ({net}); interfaces:\n{have}")
    for other, net in c.neighbours(svc):
        for onet, addr in c.services[other]["addrs"].items():
            if onet not in c.services[svc]["addrs"]:
                run(ns + ["ip", "route", "replace", f"{addr}/32", "dev", ifname(c, svc, net)])


def up(c):
    eng = engine()
    if eng == "docker":
        run(["docker", "compose", "-f", c.path, "up", "-d"])
    else:
        for net, n in c.networks.items():
            name = f"{c.project}_{net}"
            if run(["podman", "network", "exists", name], check=False).returncode == 0:
                continue
            argv = ["podman", "network", "create", "--subnet", n["subnet"]]
            if n["internal"]:
                argv.append("--internal")
            if n["mtu"]:
                argv += ["--opt", f"mtu={n['mtu']}"]
            run(argv + [name])
        for svc, s in c.services.items():
            argv = ["podman", "run", "-d", "--name", c.container(svc, eng), "--hostname", s["hostname"]]
            for net, addr in s["addrs"].items():
                argv += ["--network", f"{c.project}_{net}:ip={addr},interface_name={net}"]
            for k, v in s["environment"].items():
                argv += ["-e", f"{k}={v}"]
            for v in s["volumes"]:
                argv += ["-v", v]
            if s["entrypoint"]:
                ep = s["entrypoint"]
                argv += ["--entrypoint", ep if isinstance(ep, str) else json.dumps(ep)]
            run(argv + [s["image"]] + [str(a) for a in s["command"]])
    for svc in c.services:
        routes(c, svc, eng)
    print(f"compose: up: {', '.join(c.container(s, eng) for s in c.services)}")


def down(c):
    eng = engine()
    if eng == "docker":
        run(["docker", "compose", "-f", c.path, "down", "-t", "5"], check=False)
        return
    for svc in c.services:
        run(["podman", "rm", "-f", "-t", "5", c.container(svc, eng)], check=False)
    for net in c.networks:
        run(["podman", "network", "rm", "-f", f"{c.project}_{net}"], check=False)


def link(c, svc, net, state):
    """Carrier of the host's side of the container's veth on that network: its cable pulled."""
    eng = engine()
    pid = pid_of(c, svc, eng)
    dev = ifname(c, svc, net)
    # "N: wifi@ifM: ...": M is the index of its peer, the host's side.
    shown = run(["nsenter", "-t", pid, "-n", "ip", "-o", "link", "show", dev]).stdout
    m = re.search(rf"^\d+: {re.escape(dev)}@if(\d+):", shown)
    if not m:
        raise ComposeError(f"{svc}: {dev} is not a veth: {shown.strip()}")
    iflink = m.group(1)
    for line in run(["ip", "-o", "link"]).stdout.splitlines():
        idx, name = line.split(":", 2)[:2]
        if idx.strip() == iflink:
            run(["ip", "link", "set", name.strip().split("@")[0], state])
            return
    raise ComposeError(f"{svc}: no host interface with index {iflink} ({dev} on {net})")


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    cmd = argv[1]
    c = Compose(argv[2], strict=cmd in ("configs", "up"))
    if cmd == "configs" and len(argv) == 5:
        configs(c, argv[3], argv[4])
    elif cmd == "up" and len(argv) == 3:
        up(c)
    elif cmd == "down" and len(argv) == 3:
        down(c)
    elif cmd == "link" and len(argv) == 6 and argv[5] in ("up", "down"):
        link(c, argv[3], argv[4], argv[5])
    elif cmd == "name" and len(argv) == 4:
        print(c.container(argv[3], engine()))
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except ComposeError as e:
        print(f"compose: {e}", file=sys.stderr)
        sys.exit(1)
