"""The Helm chart deploy/helm/slabfarm (docs/deploy.md "Helm"): `helm lint` passes with the
default values and with keys made by the chart; `helm template` renders, and its manifests
(read with python3-yaml) wire the master's StatefulSet, its spool claim, the Service's farm and
metrics ports with Prometheus' annotations, the workers' Deployment (replicas or an HPA), and
the Secrets each pod mounts, with the entrypoint's environment naming the mounted files.
Helm comes from scripts/setup --test (a Go module build); without it these tests skip."""

from __future__ import annotations

import base64
import shutil
import subprocess
from pathlib import Path

import pytest

from build_tree import SOURCE

yaml = pytest.importorskip("yaml", reason="python3-yaml (scripts/setup --test) reads the rendered manifests")

CHART = SOURCE / "deploy/helm/slabfarm"
HELM = shutil.which("helm") or "/usr/local/bin/helm"
pytestmark = pytest.mark.skipif(not Path(HELM).is_file(), reason="helm not found: scripts/setup --test builds it")

KEYS = {"keys.create": "true", "master.http.token": "s3cret-token"}
KEY_FILES = {"keys.masterKey": "public M\nsecret S\n", "keys.authorized": "worker W w\n",
             "keys.workerKey": "public W\nsecret T\n", "keys.masterPub": "M\n"}


def helm(*args, files: dict[str, str] | None = None, tmp: Path | None = None) -> subprocess.CompletedProcess:
    extra = []
    for key, text in (files or {}).items():
        path = tmp / key
        path.write_text(text)
        extra += ["--set-file", f"{key}={path}"]
    return subprocess.run([HELM, *args, *extra], capture_output=True, text=True, timeout=120)


def sets(values: dict[str, str]) -> list[str]:
    return [a for k, v in values.items() for a in ("--set", f"{k}={v}")]


def render(tmp: Path, values: dict[str, str], files: dict[str, str] | None = None) -> dict[tuple[str, str], dict]:
    proc = helm("template", "farm", str(CHART), *sets(values), files=files, tmp=tmp)
    assert proc.returncode == 0, proc.stderr
    docs = [d for d in yaml.safe_load_all(proc.stdout) if d]
    return {(d["kind"], d["metadata"]["name"]): d for d in docs}


def env_of(container: dict) -> dict[str, str]:
    return {e["name"]: e.get("value", e.get("valueFrom")) for e in container["env"]}


def test_helm_lint_passes(tmp_path):
    for values, files in (({}, None), (KEYS, KEY_FILES), ({"keys.enabled": "false", "insecure": "true"}, None)):
        proc = helm("lint", "--strict", str(CHART), *sets(values), files=files, tmp=tmp_path)
        assert proc.returncode == 0 and "0 chart(s) failed" in proc.stdout, proc.stdout + proc.stderr


def test_no_keys_without_insecure_is_refused(tmp_path):
    proc = helm("template", "farm", str(CHART), "--set", "keys.enabled=false")
    assert proc.returncode != 0 and "keys.enabled=false needs insecure=true" in proc.stderr, proc.stderr


def test_the_master_statefulset_service_and_secrets(tmp_path):
    m = render(tmp_path, KEYS, KEY_FILES)
    sts = m[("StatefulSet", "farm-slabfarm-master")]
    svc = m[("Service", "farm-slabfarm-master")]
    assert sts["spec"]["replicas"] == 1 and sts["spec"]["serviceName"] == "farm-slabfarm-master"
    pod = sts["spec"]["template"]
    (c,) = pod["spec"]["containers"]
    assert c["image"] == "slabfarm:0.1.0" and c["args"] == ["master"]
    env = env_of(c)
    assert env["SLABFARM_BIND"] == "tcp://0.0.0.0:7450" and env["SLABFARM_SPOOL"] == "/var/lib/slabfarm/spool"
    assert env["SLABFARM_KEY"] == "/etc/slabfarm/keys/master.key"
    assert env["SLABFARM_AUTHORIZED"] == "/etc/slabfarm/keys/authorized"
    assert env["SLABFARM_HTTP"] == "0.0.0.0:9450" and env["SLABFARM_HTTP_TOKEN"] == "/etc/slabfarm/keys/http-token"
    assert "SLABFARM_INSECURE" not in env
    assert {p["name"]: p["containerPort"] for p in c["ports"]} == {"farm": 7450, "http": 9450}
    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        assert c[probe]["tcpSocket"]["port"] == "farm", probe
    assert c["resources"]["requests"]["cpu"] == "1"
    mounts = {v["name"]: v["mountPath"] for v in c["volumeMounts"]}
    assert mounts == {"spool": "/var/lib/slabfarm", "keys": "/etc/slabfarm/keys"}
    (claim,) = sts["spec"]["volumeClaimTemplates"]
    assert claim["metadata"]["name"] == "spool" and claim["spec"]["resources"]["requests"]["storage"] == "20Gi"
    volumes = {v["name"]: v for v in pod["spec"]["volumes"]}
    master_secret = volumes["keys"]["secret"]["secretName"]
    secret = m[("Secret", master_secret)]
    assert {k: base64.b64decode(v).decode() for k, v in secret["data"].items()} == {
        "master.key": KEY_FILES["keys.masterKey"], "authorized": KEY_FILES["keys.authorized"],
        "http-token": "s3cret-token"}
    scrape = {"prometheus.io/scrape": "true", "prometheus.io/port": "9450", "prometheus.io/path": "/metrics"}
    assert pod["metadata"]["annotations"] == scrape and svc["metadata"]["annotations"] == scrape
    assert {p["name"]: (p["port"], p["targetPort"]) for p in svc["spec"]["ports"]} == \
        {"farm": (7450, "farm"), "http": (9450, "http")}
    assert svc["spec"]["selector"] == pod["metadata"]["labels"]
    assert pod["spec"]["securityContext"]["runAsUser"] == 7450


def test_the_workers_deployment_and_its_secret(tmp_path):
    m = render(tmp_path, {**KEYS, "worker.replicas": "5", "worker.threads": "8"}, KEY_FILES)
    dep = m[("Deployment", "farm-slabfarm-worker")]
    assert dep["spec"]["replicas"] == 5 and ("HorizontalPodAutoscaler", "farm-slabfarm-worker") not in m
    pod = dep["spec"]["template"]
    (c,) = pod["spec"]["containers"]
    assert c["args"] == ["worker"]
    env = env_of(c)
    svc = m[("Service", "farm-slabfarm-master")]
    assert env["SLABFARM_MASTER"] == f"tcp://{svc['metadata']['name']}:7450"
    assert env["SLABFARM_WORKER_ID"] == {"fieldRef": {"fieldPath": "metadata.name"}}
    assert env["SLABFARM_THREADS"] == "8"
    assert env["SLABFARM_KEY"] == "/etc/slabfarm/keys/worker.key"
    assert env["SLABFARM_MASTER_KEY"] == "/etc/slabfarm/keys/master.pub"
    volumes = {v["name"]: v for v in pod["spec"]["volumes"]}
    secret = m[("Secret", volumes["keys"]["secret"]["secretName"])]
    assert sorted(secret["data"]) == ["master.pub", "worker.key"], "a worker must not mount the master's secret key"
    assert "emptyDir" in volumes["cache"]
    assert pod["spec"]["terminationGracePeriodSeconds"] == 120
    assert "annotations" not in pod["metadata"], "workers have no metrics port"


def test_autoscaling_replaces_replicas(tmp_path):
    m = render(tmp_path, {"worker.autoscaling.enabled": "true", "worker.autoscaling.maxReplicas": "20"})
    dep = m[("Deployment", "farm-slabfarm-worker")]
    hpa = m[("HorizontalPodAutoscaler", "farm-slabfarm-worker")]
    assert "replicas" not in dep["spec"]
    assert hpa["spec"]["scaleTargetRef"] == {"apiVersion": "apps/v1", "kind": "Deployment", "name": "farm-slabfarm-worker"}
    assert hpa["spec"]["maxReplicas"] == 20 and hpa["spec"]["metrics"][0]["resource"]["name"] == "cpu"


def test_existing_secrets_and_an_insecure_farm(tmp_path):
    m = render(tmp_path, {"keys.masterSecret": "studio-master", "keys.workerSecret": "studio-workers"})
    assert not [k for k in m if k[0] == "Secret"], "existing Secrets are used, not made"
    sts = m[("StatefulSet", "farm-slabfarm-master")]
    dep = m[("Deployment", "farm-slabfarm-worker")]
    assert {v["name"]: v["secret"]["secretName"] for v in sts["spec"]["template"]["spec"]["volumes"]} == {"keys": "studio-master"}
    assert {v["name"]: v.get("secret", {}).get("secretName") for v in dep["spec"]["template"]["spec"]["volumes"]} == \
        {"cache": None, "keys": "studio-workers"}
    open_farm = render(tmp_path, {"keys.enabled": "false", "insecure": "true", "master.http.enabled": "false"})
    c = open_farm[("StatefulSet", "farm-slabfarm-master")]["spec"]["template"]["spec"]["containers"][0]
    env = env_of(c)
    assert env["SLABFARM_INSECURE"] == "1" and "SLABFARM_KEY" not in env and "SLABFARM_HTTP" not in env
    assert [p["name"] for p in c["ports"]] == ["farm"]
    svc = open_farm[("Service", "farm-slabfarm-master")]
    assert [p["name"] for p in svc["spec"]["ports"]] == ["farm"] and not svc["metadata"].get("annotations")
