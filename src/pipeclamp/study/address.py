"""The address of a dask.distributed scheduler, checked before anything connects to it.

A study runs on a scheduler given as ``tcp://HOST:PORT`` or ``tls://HOST:PORT`` (a host name, an
IPv4 address or a bracketed IPv6 address, and a port from 1 to 65535), ``HOST:PORT`` (taken as
tcp), or the name of a scheduler file that exists (the JSON file ``dask scheduler
--scheduler-file`` writes). Anything else (another scheme such as ``inproc://``, ``ucx://`` or
``http://``, a missing host or port, text with spaces or control characters) is refused in one
line before any connection; a connection waits at most :data:`CONNECT_TIMEOUT` seconds.
"""

from __future__ import annotations

import os
import re
from urllib.parse import urlsplit

from ..errors import InputError, shown

#: Seconds a connection to the scheduler may take.
CONNECT_TIMEOUT = 5
#: Schemes taken (the others of dask.distributed need a process of their own or extra packages).
SCHEMES = ("tcp", "tls")
#: The forms, for the message.
FORMS = "tcp://HOST:PORT, tls://HOST:PORT, HOST:PORT or a scheduler file that exists"

_HOST = re.compile(r"^(?:[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?)(?:\.[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*$")
_BARE = re.compile(r"^([^:/\s]+):([0-9]+)$")


def _check_host_port(text: str, host, port_text) -> None:
    if not host:
        raise InputError(f"scheduler: {shown(text)} has no host; expected {FORMS}")
    if ":" in host:  # IPv6, given in brackets
        import ipaddress

        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise InputError(f"scheduler: {shown(host)} is not a host name or an IP address; expected {FORMS}") from None
    elif not _HOST.match(host):
        raise InputError(f"scheduler: {shown(host)} is not a host name or an IP address; expected {FORMS}")
    if port_text is None or not str(port_text).isdigit() or not 1 <= int(port_text) <= 65535:
        raise InputError(f"scheduler: {shown(text)} needs a port from 1 to 65535; expected {FORMS}")


def _check_tls() -> None:
    """A tls:// scheduler needs certificates in dask's configuration (``distributed.comm.tls``)."""
    from distributed.security import Security

    try:
        context = Security().get_connection_args("client").get("ssl_context")
    except Exception as exc:  # noqa: BLE001 - a bad configuration: one line
        raise InputError(f"scheduler: tls:// needs dask's TLS configuration, which does not load ({exc})") from None
    if context is None:
        raise InputError("scheduler: tls:// needs certificates in dask's configuration (distributed.comm.tls.ca-file, "
                         "distributed.comm.tls.client.cert and key); none are set")


def scheduler_address(address) -> dict:
    """The keyword arguments of ``distributed.Client`` for ``address`` (module docstring):
    ``{"address": "tcp://HOST:PORT"}`` or ``{"scheduler_file": PATH}``; InputError otherwise."""
    if not isinstance(address, str) or not address:
        raise InputError(f"scheduler: expected {FORMS}, got {shown(address)}")
    if len(address) > 1000 or not address.isprintable() or any(c.isspace() for c in address):
        raise InputError(f"scheduler: expected {FORMS}, got {shown(address)}")
    if "://" in address:
        scheme = address.split("://", 1)[0].lower()
        if scheme not in SCHEMES:
            raise InputError(f"scheduler: the scheme {shown(scheme + '://')} is not taken; expected {FORMS}")
        try:
            parts = urlsplit(address)
            host, port = parts.hostname, parts.port
        except ValueError:
            raise InputError(f"scheduler: {shown(address)} needs a port from 1 to 65535; expected {FORMS}") from None
        if parts.path not in ("", "/") or parts.query or parts.fragment or parts.username or parts.password:
            raise InputError(f"scheduler: {shown(address)} has more than a host and a port; expected {FORMS}")
        netloc_port = parts.netloc.rsplit(":", 1)[1] if ":" in parts.netloc.rsplit("]", 1)[-1] else None
        _check_host_port(address, host, None if port is None else netloc_port)
        if scheme == "tls":
            _check_tls()
        return {"address": f"{scheme}://{parts.netloc}"}
    m = _BARE.match(address)
    if m and not os.path.exists(address):
        _check_host_port(address, m.group(1), m.group(2))
        return {"address": f"tcp://{address}"}
    if os.path.isfile(address):
        return {"scheduler_file": address}
    raise InputError(f"scheduler: {shown(address)} is neither an address nor a scheduler file that exists; "
                     f"expected {FORMS}")


def connect(address):
    """A ``dask.distributed.Client`` connected to the scheduler at ``address`` (its form checked
    first, :func:`scheduler_address`), within :data:`CONNECT_TIMEOUT` s; one InputError line where it
    cannot be reached. A client that never connected closes without a traceback at exit."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a core dependency
        raise InputError("--scheduler: dask.distributed is not installed (pip install distributed)") from None
    where = scheduler_address(address)

    class _Client(Client):
        def __del__(self):  # a client that never connected has nothing to close (no traceback at exit)
            if getattr(self, "status", None) in ("running", "connecting"):
                try:
                    super().__del__()
                except Exception:  # noqa: BLE001
                    pass

    try:
        return _Client(**where, timeout=f"{CONNECT_TIMEOUT}s", set_as_default=False)
    except Exception as exc:  # noqa: BLE001 - any failure to connect is the address's: one line
        raise InputError(f"scheduler: cannot reach the dask.distributed scheduler at {address} within "
                         f"{CONNECT_TIMEOUT} s ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})"
                         ) from None
