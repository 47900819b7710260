"""The one strict parse of a URDF's bytes, shared by every reader of the file.

wip_pin reads a URDF with two parsers: lxml for the structure
(:mod:`wip_pin.robot.urdf_elements` reads the links and joints from the tree
parsed here), and Pinocchio's urdfdom (tinyxml2) for the dynamics. Where they
could read a file differently, the file is refused here, before either sees
it: what lxml's strict mode refuses (a recovering parser would drop the rest
of the file), any DTD or entity, encodings other than UTF-8, names the two
normalise differently. Pinocchio is given the same bytes
(:func:`wip_pin.engine.model.check_models_agree` compares what each built).
"""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from wip_pin.exceptions import UrdfError
from wip_pin.input_files import URDF_SIZE_LIMIT, read_regular_file

#: The one XML parser of URDF files: strict (no recovery: a document lxml
#: refuses is refused, never read in part), no entity substitution, no DTD
#: loading, no network, lxml's default size limits (a text node or comment
#: over 10 MB, nesting deeper than 256 are refused).
_STRICT_PARSER_OPTIONS = dict(
    recover=False,
    resolve_entities=False,
    load_dtd=False,
    dtd_validation=False,
    no_network=True,
    huge_tree=False,
    remove_comments=True,
    remove_pis=True,
)

#: Encodings a URDF may declare: Pinocchio's parser (urdfdom, tinyxml2)
#: reads every file as UTF-8 whatever it declares, so any other declaration
#: would make the two readers see different names.
_UTF8_NAMES = ("utf-8", "utf8")


def parse_urdf_xml(label: str, data: bytes) -> etree._Element:
    """Parse URDF bytes once, strictly, and return the ``<robot>`` element.

    Refused, each with one :class:`UrdfError`: more than
    :data:`~wip_pin.input_files.URDF_SIZE_LIMIT` bytes, bytes that are not UTF-8 or
    declare another encoding, malformed XML (including what lxml's limits
    refuse), any DOCTYPE (and so any entity declaration: URDF needs none, and
    entities are how XML bombs and external-entity reads work), a root that
    is not ``<robot name=...>``, and link or joint names holding whitespace or
    control characters (XML parsers normalise those differently).
    """
    if len(data) > URDF_SIZE_LIMIT:  # URDF text from a trajectory or the API, bounded as a file is
        raise UrdfError(label, f"is {len(data)} bytes, larger than the {URDF_SIZE_LIMIT} bytes accepted for a URDF")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UrdfError(label, f"cannot read as UTF-8 text: {exc}") from None
    if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
        raise UrdfError(label, "has a DOCTYPE or entity declaration: refused (a URDF needs neither)")
    parser = etree.XMLParser(**_STRICT_PARSER_OPTIONS)
    try:
        tree = etree.ElementTree(etree.fromstring(data, parser=parser))
    except etree.XMLSyntaxError as exc:
        raise UrdfError(label, f"malformed XML ({exc})") from None
    except (ValueError, RecursionError, MemoryError) as exc:
        raise UrdfError(label, f"malformed XML ({type(exc).__name__}: {exc})") from None
    docinfo = tree.docinfo
    if docinfo.doctype or docinfo.internalDTD is not None or docinfo.externalDTD is not None:
        raise UrdfError(label, "has a DOCTYPE or entity declaration: refused (a URDF needs neither)")
    if docinfo.encoding and docinfo.encoding.lower() not in _UTF8_NAMES:
        raise UrdfError(
            label, f"declares encoding '{docinfo.encoding}': expected UTF-8 (what Pinocchio's parser reads)"
        )
    root = tree.getroot()
    if not isinstance(root.tag, str) or root.tag != "robot":
        raise UrdfError(label, f"not a URDF: root element is <{root.tag}>, expected <robot>")
    if not root.get("name"):
        raise UrdfError(label, "not a URDF: <robot> has no name attribute")
    for element in root.iter():
        if not isinstance(element.tag, str):
            raise UrdfError(label, f"holds an XML node lxml keeps unparsed ({element!r}): refused")
    _check_names(label, root)
    _check_inertials(label, root)
    etree.cleanup_namespaces(root)
    return root


def _check_names(label: str, root: etree._Element) -> None:
    """Refuse link and joint names that the two URDF readers could read differently."""
    references = [(e.tag, e.get("name")) for e in root.findall("link") + root.findall("joint")]
    for joint in root.findall("joint"):
        references += [
            (f"joint '{joint.get('name')}' {end}", e.get("link"))
            for end in ("parent", "child")
            for e in joint.findall(end)
        ]
    for where, name in references:
        if name is None:
            continue
        if not name or any(c.isspace() or not c.isprintable() for c in name) or name != name.strip():
            raise UrdfError(
                label,
                f"{where} name {name!r} is empty or holds whitespace or control characters: "
                "use letters, digits and punctuation (XML parsers normalise such names differently)",
            )
    links = [e.get("name") for e in root.findall("link")]
    duplicates = sorted({n for n in links if links.count(n) > 1})
    if duplicates:
        raise UrdfError(label, f"link name '{duplicates[0]}' is used for two links: link names must be unique")
    children: dict[str, str] = {}
    for joint in root.findall("joint"):
        for child in joint.findall("child"):
            link = child.get("link")
            if link in children:
                raise UrdfError(
                    label,
                    f"link '{link}' has two parents (joints '{children[link]}' and '{joint.get('name')}'): "
                    "a URDF is a tree, each link the child of at most one joint",
                )
            children[link] = joint.get("name")


_INERTIA_ATTRIBUTES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _check_inertials(label: str, root: etree._Element) -> None:
    """Refuse an ``<inertial>`` without its mass or one of the six inertia values (urdfdom refuses them too)."""
    for link in root.findall("link"):
        for inertial in link.findall("inertial"):
            mass = inertial.find("mass")
            if mass is None or mass.get("value") is None:
                raise UrdfError(label, f"link '{link.get('name')}': <inertial> has no <mass value=...>")
            inertia = inertial.find("inertia")
            missing = [a for a in _INERTIA_ATTRIBUTES if inertia is None or inertia.get(a) is None]
            if missing:
                raise UrdfError(
                    label,
                    f"link '{link.get('name')}': <inertial> has no {', '.join(missing)}: expected "
                    "<inertia ixx=... ixy=... ixz=... iyy=... iyz=... izz=.../> with all six values",
                )


def read_urdf_bytes(path: str | Path) -> bytes:
    """The bytes of a URDF file (a regular file of at most :data:`URDF_SIZE_LIMIT` bytes).

    Raises:
        UrdfError: When the file is missing, a directory, a device or FIFO,
            unreadable or too large.
    """
    return read_regular_file(path, URDF_SIZE_LIMIT, "a URDF file", UrdfError, "no such URDF file")


def read_urdf_text(path: str | Path) -> str:
    """The text of a URDF file (UTF-8).

    Raises:
        UrdfError: When the file is missing, a directory, unreadable or not UTF-8.
    """
    try:
        return read_urdf_bytes(path).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UrdfError(str(path), f"cannot read as UTF-8 text: {exc}") from None


def describe_source(source: str | Path | bytes) -> tuple[str, bytes, Path | None]:
    """Return (label for messages, URDF bytes, directory for relative files).

    Bytes are always URDF content; a str is URDF text when it holds ``<``,
    else a path (as is a :class:`~pathlib.Path`).
    """
    if isinstance(source, bytes):
        return "<URDF text>", source, None
    if isinstance(source, Path) or ("<" not in source):
        path = Path(source)
        return str(path), read_urdf_bytes(path), path.resolve().parent
    return "<URDF text>", source.encode("utf-8"), None


__all__ = ["describe_source", "parse_urdf_xml", "read_urdf_bytes", "read_urdf_text"]
