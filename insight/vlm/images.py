"""Images as the VLM sees them: encoded once, hashed for cache keys, labelled by role."""

from __future__ import annotations

import base64
import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: what callers may pass: an HxWx3 uint8 RGB array, encoded PNG/JPEG bytes, or a file path
ImageInput = np.ndarray | bytes | Path | str


@dataclass(frozen=True)
class EncodedImage:
    data: bytes
    mime_type: str
    sha256: str

    def data_url(self) -> str:
        return f"data:{self.mime_type};base64,{base64.b64encode(self.data).decode()}"


def _sniff(data: bytes) -> str:
    if data.startswith(b"\x89PNG"):
        return "image/png"
    if data.startswith(b"\xff\xd8"):
        return "image/jpeg"
    raise ValueError("image bytes are neither PNG nor JPEG")


def encode_image(image: ImageInput, fmt: str = "png") -> EncodedImage:
    """Encode an RGB array (or pass encoded bytes through); the hash is over what is sent."""
    if isinstance(image, (str, Path)):
        image = Path(image).read_bytes()
    if isinstance(image, (bytes, bytearray)):
        data = bytes(image)
        mime = _sniff(data)
    else:
        import cv2

        arr = np.asarray(image)
        if arr.dtype != np.uint8 or arr.ndim != 3 or arr.shape[2] != 3:
            raise ValueError(f"expected an HxWx3 uint8 RGB image, got {arr.dtype} {arr.shape}")
        ok, buf = cv2.imencode(f".{fmt}", np.ascontiguousarray(arr[..., ::-1]))
        if not ok:
            raise ValueError(f"could not encode image as {fmt}")
        data, mime = buf.tobytes(), f"image/{fmt}"
    return EncodedImage(data=data, mime_type=mime, sha256=hashlib.sha256(data).hexdigest())
