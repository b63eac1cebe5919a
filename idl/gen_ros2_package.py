#!/usr/bin/env python3
"""Generate the ROS 2 interface package of dockline's messages from the IDL files.

Writes idl/ros2/dockline_msgs/: one `.msg` file per struct (`Image_` -> `msg/Image.msg`,
fields in IDL order with ROS 2's type names, the IDL comments with their units, and the
struct's constants `Image__X` as `X`), plus `package.xml` and a `CMakeLists.txt` for colcon
(rosidl_generate_interfaces). A ROS 2 machine that builds the package (`colcon build`)
gets the DDS type `dockline_msgs::msg::dds_::Image_` with the same members as dockline's,
so `ros2 topic echo /vehicle/camera/image` decodes dockline's samples.

Constants whose group has no struct (`ParamType__BOOL`) become a message of constants
only (`msg/ParamType.msg`), as rcl_interfaces/ParameterType is.

Usage: gen_ros2_package.py --base-dir idl/ -o idl/ros2/dockline_msgs FILE.idl...
       gen_ros2_package.py --base-dir idl/ --check idl/ros2/dockline_msgs FILE.idl...
(--check: exit 1 naming every file that differs from what would be generated: the ctest
`ros2_package_sync` keeps the checked-in package true to the IDL.) Standard library only.
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gen_reflection import IdlError, Model  # noqa: E402  (the one IDL parser)

PACKAGE = "dockline_msgs"
VERSION = "0.1.0"
# IDL primitive -> ROS 2 .msg type (the inverse of rosidl's msg -> IDL mapping).
ROS2_PRIM = {
    "boolean": "bool", "octet": "byte", "char": "char",
    "int8": "int8", "uint8": "uint8", "int16": "int16", "uint16": "uint16",
    "int32": "int32", "uint32": "uint32", "int64": "int64", "uint64": "uint64",
    "float": "float32", "double": "float64",
}
HEADER = "# Generated from idl/{src} by idl/gen_ros2_package.py: do not edit; change the IDL.\n"


def msg_name(struct_name: str) -> str:
    return struct_name[:-1] if struct_name.endswith("_") else struct_name


def elem_type(t, st, m) -> str:
    if t.kind == "prim":
        if t.prim == "char":
            # rosidl maps .msg `char` to IDL uint8: an IDL char has no .msg spelling.
            raise IdlError(f"{st.file}:{m.line}: {st.name}.{m.name}: IDL char has no ROS 2 .msg type")
        return ROS2_PRIM[t.prim]
    if t.kind == "string":
        return f"string<={t.bound}" if t.bound else "string"
    if t.kind == "struct":
        pkg = [s for s in t.struct.scope if s not in ("msg", "dds_")]
        # Qualified even within the package: a bare `Header` is std_msgs/Header to ROS 1
        # tools and to @foxglove/rosmsg.
        return f"{'/'.join(pkg)}/{msg_name(t.struct.name)}"
    raise IdlError(f"{st.file}:{m.line}: {st.name}.{m.name}: nested sequences have no ROS 2 .msg type")


def field_type(m, st) -> str:
    t = m.type
    if len(m.dims) > 1:
        raise IdlError(f"{st.file}:{m.line}: {st.name}.{m.name}: multi-dimensional arrays have no ROS 2 .msg type")
    if t.kind == "sequence":
        base = elem_type(t.elem, st, m)
        if m.dims:
            raise IdlError(f"{st.file}:{m.line}: {st.name}.{m.name}: arrays of sequences have no ROS 2 .msg type")
        return f"{base}[<={t.bound}]" if t.bound else f"{base}[]"
    base = elem_type(t, st, m)
    return f"{base}[{m.dims[0]}]" if m.dims else base


def comment(unit: str, doc: str) -> str:
    text = ((f"[{unit}] " if unit else "") + doc).strip()
    return f"  # {text}" if text else ""


def const_line(c, short: str) -> str:
    prim = ROS2_PRIM.get(c.type_text, "string" if c.type_text.startswith("string") else None)
    if prim is None:
        raise IdlError(f"constant {c.name}: type {c.type_text} has no ROS 2 .msg type")
    value = c.value
    if prim == "bool":
        value = "true" if c.py_value else "false"
    return f"{prim} {short}={value}" + comment("", c.note)


def generate(model: Model) -> dict:
    files = {}
    structs = [s for s in model.structs if s.scope[:1] == (PACKAGE,)]
    names = {msg_name(s.name): s for s in structs}
    # Constants by group: Image__X -> group Image.
    groups = {}
    for c in model.consts:
        if "__" not in c.name:
            raise IdlError(f"constant {c.name}: not named <Struct>__<NAME>, so no message holds it")
        g, short = c.name.split("__", 1)
        groups.setdefault(g, []).append((c, short))
    for name, st in names.items():
        lines = [HEADER.format(src=st.file)]  # st.file: relative to idl/
        if st.doc:
            lines += [f"# {d}" for d in st.doc.split("\n")]
        consts = groups.pop(name, [])
        if consts:
            lines.append("")
            for c, short in consts:
                if c.doc:
                    lines += [f"# {d}" for d in c.doc.split("\n")]
                lines.append(const_line(c, short))
        lines.append("")
        for m in st.members:
            lines.append(f"{field_type(m, st)} {m.name}" + comment(m.unit, m.doc))
        files[f"msg/{name}.msg"] = "\n".join(lines).rstrip("\n") + "\n"
    for g, consts in groups.items():
        lines = [HEADER.format(src="dockline_msgs (constants " + g + "__*)"),
                 f"# Constants {g}__* of the IDL; no message carries this type (as rcl_interfaces/ParameterType).", ""]
        for c, short in consts:
            if c.doc:
                lines += [f"# {d}" for d in c.doc.split("\n")]
            lines.append(const_line(c, short))
        files[f"msg/{g}.msg"] = "\n".join(lines) + "\n"
    msgs = sorted(files)
    files["package.xml"] = f"""<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Generated by idl/gen_ros2_package.py from dockline's IDL: do not edit. -->
<package format="3">
  <name>{PACKAGE}</name>
  <version>{VERSION}</version>
  <description>dockline's messages (AUV docking: sonar, camera, perception, guidance, dock winch) for ROS 2 tools: ros2 topic echo of a running dockline over rmw_cyclonedds, rosbag2.</description>
  <maintainer email="dockline@example.invalid">dockline</maintainer>
  <!-- dockline has not chosen a license yet -->
  <license>TBD</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
"""
    listed = "\n".join(f'  "{m}"' for m in msgs)
    files["CMakeLists.txt"] = f"""# Generated by idl/gen_ros2_package.py from dockline's IDL: do not edit.
cmake_minimum_required(VERSION 3.8)
project({PACKAGE})

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${{PROJECT_NAME}}
{listed}
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
"""
    return files


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+", help="IDL files")
    ap.add_argument("--base-dir", required=True, help="root of the IDL include paths (idl/)")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("-o", "--output", help="package directory to write")
    g.add_argument("--check", help="package directory to compare with")
    args = ap.parse_args(argv)
    base = os.path.realpath(args.base_dir)
    model = Model(base)
    try:
        for f in args.files:
            model.load(f, [base])
        files = generate(model)
    except IdlError as e:
        print(f"gen_ros2_package.py: error: {e}", file=sys.stderr)
        return 1
    if args.check:
        bad = []
        for rel, text in sorted(files.items()):
            p = os.path.join(args.check, rel)
            if not os.path.isfile(p) or open(p, encoding="utf-8").read() != text:
                bad.append(rel)
        msgdir = os.path.join(args.check, "msg")
        extra = sorted(f"msg/{n}" for n in (os.listdir(msgdir) if os.path.isdir(msgdir) else []) if f"msg/{n}" not in files)
        for rel in bad:
            print(f"{os.path.join(args.check, rel)}: differs from the IDL (regenerate: python3 idl/gen_ros2_package.py)")
        for rel in extra:
            print(f"{os.path.join(args.check, rel)}: no IDL struct or constants behind it")
        if bad or extra:
            return 1
        print(f"ros2 package: {len(files)} files match the IDL")
        return 0
    for rel, text in files.items():
        p = os.path.join(args.output, rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with open(p, "w", encoding="utf-8") as f:
            f.write(text)
    msgdir = os.path.join(args.output, "msg")
    for n in os.listdir(msgdir):
        if f"msg/{n}" not in files:
            os.remove(os.path.join(msgdir, n))
    print(f"wrote {len(files)} files into {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
