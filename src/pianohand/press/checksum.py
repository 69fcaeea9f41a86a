"""The checksum of a press model file: SHA-256 over every one of its fields."""

from __future__ import annotations

import hashlib

import torch


def contents_digest(contents: dict) -> str:
    """SHA-256 over every field of a model file but its digests (dict keys sorted, tensors
    by dtype, shape and bytes): any change to any field fails the check."""
    h = hashlib.sha256()

    def feed(x) -> None:
        if isinstance(x, dict):
            h.update(b"{")
            for k in sorted(x, key=str):
                if k not in ("weights_sha256", "contents_sha256"):  # the digests (weights': older files)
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
