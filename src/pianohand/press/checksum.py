"""Checksums of a press model file: of its weights, and of every one of its fields."""

from __future__ import annotations

import hashlib

import torch


def weights_digest(contents: dict) -> str:
    """SHA-256 over every finger's network weights (in a fixed order): a damaged file whose
    zip structure survived still fails this check."""
    h = hashlib.sha256()
    for code in sorted(contents.get("fingers", {})):
        f = contents["fingers"][code]
        for state in [f.get("mdn_state", {})] + list(f.get("duration_states", [])):
            for name in sorted(state):
                h.update(name.encode())
                h.update(state[name].detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


def contents_digest(contents: dict) -> str:
    """SHA-256 over every field of a model file but its digests (dict keys sorted, tensors
    by dtype, shape and bytes): any change to any field fails the check."""
    h = hashlib.sha256()

    def feed(x) -> None:
        if isinstance(x, dict):
            h.update(b"{")
            for k in sorted(x, key=str):
                if k not in ("weights_sha256", "contents_sha256"):
                    h.update(repr(str(k)).encode())
                    feed(x[k])
            h.update(b"}")
        elif isinstance(x, (list, tuple)):
            h.update(b"[")
            for v in x:
                feed(v)
            h.update(b"]")
        elif isinstance(x, torch.Tensor):
            t = x.detach().cpu().contiguous()
            h.update(f"T{t.dtype}{tuple(t.shape)}".encode())
            h.update(t.numpy().tobytes())
        else:
            h.update(f"{type(x).__name__}:{x!r};".encode())

    feed(contents)
    return h.hexdigest()
