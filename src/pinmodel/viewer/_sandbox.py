"""The mesh sandbox: which files a URDF's visual geometry may make the viewer read.

Pinocchio reads whatever file a ``<mesh filename>`` names, and the viewer sends its bytes (and
those of a COLLADA file's textures) to the browser. Before any geometry is loaded,
:func:`sandbox_meshes` checks every visual mesh reference and accepts only

* ``package://PKG/REL``: PKG a plain directory name, REL without ``..``, resolved (symlinks
  followed) inside the package root PKG, which is either an ancestor directory of the URDF
  file named PKG (a URDF refers to its own package) or ``<dir>/PKG`` for a directory ``<dir>``
  of ``package_dirs`` (directories the caller trusts);
* a relative path without ``..``, resolved inside the URDF file's directory.

Absolute paths, ``..`` segments, ``file://`` and every other URI scheme are refused. For a
COLLADA file (``.dae``), every ``<init_from>`` (and COLLADA 1.5 ``<ref>``) reference is checked
in the same way against the mesh's own package root; for a Wavefront file (``.obj``), every
``mtllib``. The accepted meshes are rewritten to their resolved absolute paths, so Pinocchio
loads exactly the files that were checked (and never searches ``ROS_PACKAGE_PATH``).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from pinmodel.errors import URDFError

__all__ = ["MeshSandboxError", "SandboxedURDF", "sandbox_meshes"]

_SCHEME = re.compile(r"^([A-Za-z][A-Za-z0-9+.-]*):")
_WINDOWS_DRIVE = re.compile(r"^[A-Za-z]:[\\/]")


class MeshSandboxError(URDFError):
    """A URDF's mesh (or a mesh's texture) points outside the files the viewer may read.

    Attributes:
        file: The offending reference, as written.
        link: The URDF link whose visual names it.
    """

    def __init__(self, message: str, *, file: str, link: str) -> None:
        super().__init__(message)
        self.file = file
        self.link = link


@dataclass(frozen=True)
class SandboxedURDF:
    """A URDF whose visual meshes passed the sandbox.

    Attributes:
        text: The URDF text, with every visual mesh filename replaced by its checked absolute
            path.
        meshes: The mesh files it reads, resolved.
    """

    text: str
    meshes: tuple[Path, ...]


class _NoDoctype(ET.TreeBuilder):
    def doctype(self, name: str, pubid: str | None, system: str | None) -> None:
        raise ValueError("a DOCTYPE (and with it entity declarations) is not accepted")


def _parse_xml(text: str | bytes, what: str) -> ET.Element:
    parser = ET.XMLParser(target=_NoDoctype())
    try:
        parser.feed(text)
        return parser.close()
    except (ET.ParseError, ValueError) as exc:
        raise URDFError(f"{what}: cannot parse: {exc}") from None


def _segments(ref: str) -> list[str]:
    return [s for s in re.split(r"[\\/]", ref) if s not in ("", ".")]


def _refuse_form(ref: str, where: str, link: str, *, allow_package: bool) -> str | None:
    """Check the form of a reference; return the package name of a ``package://`` one."""

    def refuse(why: str) -> MeshSandboxError:
        return MeshSandboxError(
            f"{where}: link {link!r}: mesh file {ref!r} refused: {why}", file=ref, link=link
        )

    if not ref.strip():
        raise refuse("empty file name")
    if "\x00" in ref:
        raise refuse("NUL character")
    package = None
    body = ref
    match = _SCHEME.match(ref)
    if match and not _WINDOWS_DRIVE.match(ref):
        scheme = match.group(1).lower()
        if scheme != "package" or not allow_package:
            raise refuse(
                f"the {scheme}:// scheme is not accepted (only package:// and paths relative "
                "to the URDF)"
            )
        if not ref.lower().startswith("package://"):
            raise refuse("expected package://PACKAGE/PATH")
        body = ref[len("package://") :]
        parts = body.split("/", 1)
        package = parts[0]
        body = parts[1] if len(parts) == 2 else ""
        if package in ("", ".", "..") or "\\" in package:
            raise refuse(f"bad package name {package!r}")
    if body.startswith(("/", "\\", "~")) or _WINDOWS_DRIVE.match(body):
        raise refuse("absolute paths are not accepted")
    if ".." in re.split(r"[\\/]", body):
        raise refuse("'..' segments are not accepted")
    if not _segments(body):
        raise refuse("no file in the reference")
    return package


def _inside(path: Path, root: Path) -> bool:
    try:
        path.relative_to(root)
    except ValueError:
        return False
    return True


def _package_roots(
    package: str, urdf_path: Path | None, package_dirs: Sequence[Path]
) -> list[Path]:
    roots: list[Path] = []
    if urdf_path is not None:
        roots += [a for a in urdf_path.resolve().parents if a.name == package]
    roots += [Path(d) / package for d in package_dirs]
    return roots


def _resolve_mesh(
    ref: str,
    *,
    where: str,
    link: str,
    urdf_path: Path | None,
    package_dirs: Sequence[Path],
) -> tuple[Path, Path]:
    """The checked absolute path of a URDF mesh reference, and its package root."""
    package = _refuse_form(ref, where, link, allow_package=True)
    rel = PurePosixPath(*_segments(ref[len("package://") + len(package) :] if package else ref))
    if package is None:
        if urdf_path is None:
            raise MeshSandboxError(
                f"{where}: link {link!r}: mesh file {ref!r} is relative, but the URDF has no "
                "file to be relative to (load the URDF from a file, or use package://)",
                file=ref,
                link=link,
            )
        candidates = [urdf_path.resolve().parent]
    else:
        candidates = _package_roots(package, urdf_path, package_dirs)
    tried = []
    for root in candidates:
        root_real = root.resolve()
        target = root_real / rel
        tried.append(str(target))
        if not target.exists():
            continue
        real = target.resolve(strict=True)
        if not _inside(real, root_real):
            raise MeshSandboxError(
                f"{where}: link {link!r}: mesh file {ref!r} resolves to {real}, outside its "
                f"package root {root_real} (a symbolic link escapes it)",
                file=ref,
                link=link,
            )
        if not real.is_file():
            raise MeshSandboxError(
                f"{where}: link {link!r}: mesh file {ref!r} is not a regular file ({real})",
                file=ref,
                link=link,
            )
        return real, root_real
    if package is not None and not candidates:
        hint = (
            f"package {package!r} is neither an ancestor directory of the URDF nor under one of "
            f"the package directories ({', '.join(map(str, package_dirs)) or 'none given'})"
        )
    else:
        hint = f"looked for {', '.join(tried)}"
    raise MeshSandboxError(
        f"{where}: link {link!r}: mesh file {ref!r} not found: {hint}", file=ref, link=link
    )


def _check_texture(ref: str, mesh: Path, root: Path, where: str, link: str) -> None:
    text = ref.strip()
    # Pinocchio's viewer reads every such text as a path relative to the mesh, "#id" and
    # "data:..." included: each must stay inside the package ("data:" only looks like a URL)
    if not text.lower().startswith("data:"):
        _refuse_form(text, f"{where}: mesh {mesh}", link, allow_package=False)
    target = (mesh.parent / PurePosixPath(*_segments(text))).resolve()
    if not _inside(target, root):
        raise MeshSandboxError(
            f"{where}: link {link!r}: mesh {mesh}: texture {text!r} resolves to {target}, outside "
            f"the mesh's package root {root}",
            file=text,
            link=link,
        )


def _check_dae(mesh: Path, root: Path, where: str, link: str) -> None:
    try:
        data = mesh.read_bytes()
    except OSError as exc:
        raise URDFError(f"{where}: link {link!r}: cannot read {mesh}: {exc}") from None
    tree = _parse_xml(data, f"{where}: link {link!r}: {mesh}")
    for element in tree.iter():
        # Pinocchio reads the text of any element whose full tag (its namespace included)
        # contains "init_from": check at least those, and COLLADA 1.5's <ref>
        tag = str(element.tag)
        local = tag.rsplit("}", 1)[-1]
        if ("init_from" in tag or local == "ref") and element.text and element.text.strip():
            _check_texture(element.text, mesh, root, where, link)


def _check_obj(mesh: Path, root: Path, where: str, link: str) -> None:
    try:
        lines = mesh.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise URDFError(f"{where}: link {link!r}: cannot read {mesh}: {exc}") from None
    for line in lines:
        words = line.split(maxsplit=1)
        if len(words) == 2 and words[0] == "mtllib":
            _check_texture(words[1], mesh, root, where, link)


def sandbox_meshes(
    urdf_text: str,
    *,
    urdf_path: str | Path | None = None,
    package_dirs: Sequence[str | Path] = (),
    name: str | None = None,
) -> SandboxedURDF:
    """Check every visual mesh of a URDF against the sandbox (see the module docstring).

    Args:
        urdf_text: The URDF.
        urdf_path: The file it was read from (relative meshes and a URDF's own package are
            resolved from it); None for URDF text without a file.
        package_dirs: Trusted directories holding packages: ``package://PKG/...`` may resolve
            to ``<dir>/PKG/...``.
        name: Name of the URDF for messages (default: the path, or ``<urdf text>``).

    Returns:
        The URDF with each visual mesh filename replaced by its resolved absolute path.

    Raises:
        MeshSandboxError: a mesh or texture reference is refused (file and link named).
        URDFError: the URDF (or a COLLADA file) cannot be parsed.
    """
    path = Path(urdf_path) if urdf_path is not None else None
    where = name or (str(path) if path is not None else "<urdf text>")
    dirs = [Path(d) for d in package_dirs]
    root = _parse_xml(urdf_text, where)
    meshes: list[Path] = []
    for link in root.iter("link"):
        link_name = link.get("name", "?")
        for visual in link.iter("visual"):
            for mesh in visual.iter("mesh"):
                ref = mesh.get("filename")
                if ref is None:
                    raise MeshSandboxError(
                        f"{where}: link {link_name!r}: <mesh> without a filename",
                        file="",
                        link=link_name,
                    )
                real, package_root = _resolve_mesh(
                    ref, where=where, link=link_name, urdf_path=path, package_dirs=dirs
                )
                suffix = real.suffix.lower()
                if suffix == ".dae":
                    _check_dae(real, package_root, where, link_name)
                elif suffix == ".obj":
                    _check_obj(real, package_root, where, link_name)
                mesh.set("filename", str(real))
                meshes.append(real)
    return SandboxedURDF(ET.tostring(root, encoding="unicode"), tuple(meshes))
