"""A real S3-compatible server (moto's server mode on 127.0.0.1) and the acquisition base store."""

from __future__ import annotations

import uuid

import pytest

from tests.acquisition.conftest import base_store  # noqa: F401 - the session fixture, reused


@pytest.fixture(scope="session")
def s3_server(tmp_path_factory):
    """Endpoint URL of a moto S3 server; AWS_* point boto3 (here and in worker processes) at it."""
    from moto.server import ThreadedMotoServer

    server = ThreadedMotoServer(ip_address="127.0.0.1", port=0, verbose=False)
    server.start()
    host, port = server.get_host_and_port()
    url = f"http://{host}:{port}"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("AWS_ENDPOINT_URL", url)
        mp.setenv("AWS_ACCESS_KEY_ID", "testing")
        mp.setenv("AWS_SECRET_ACCESS_KEY", "testing")
        mp.setenv("AWS_DEFAULT_REGION", "us-east-1")
        mp.setenv("INSIGHT_CACHE", str(tmp_path_factory.mktemp("insight-cache")))
        yield url
    server.stop()


@pytest.fixture
def bucket(s3_server) -> str:
    import boto3

    name = f"insight-{uuid.uuid4().hex[:10]}"
    boto3.client("s3").create_bucket(Bucket=name)
    return name
