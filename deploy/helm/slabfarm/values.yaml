# slabfarm chart values (docs/deploy.md "Helm"). Every key is used by templates/.

image:
  repository: slabfarm          # built from deploy/container/Dockerfile
  tag: ""                       # default: the chart's appVersion
  pullPolicy: IfNotPresent

# The farm's CURVE keys (docs/keys.md). The master binds every interface in its pod, which
# slabfarm allows only with keys (or `insecure: true`). Two Secrets, so a worker's pod never
# holds the master's secret key:
#   the master's: `master.key` (its key pair), `authorized` (ROLE Z85KEY NAME lines) and,
#   with master.http on, `http-token` (the HTTP bearer token);
#   the workers': `worker.key` (one key pair all workers share, listed as a worker in
#   `authorized`) and `master.pub`.
# With create: true the chart makes them from the texts below (helm --set-file); otherwise it
# uses Secrets made beforehand (kubectl create secret generic ... --from-file), named below or
# by default RELEASE-slabfarm-master-keys and RELEASE-slabfarm-worker-keys.
keys:
  enabled: true
  create: false
  masterSecret: ""
  workerSecret: ""
  masterKey: ""                 # create: the text of master.key
  authorized: ""                # create: the text of the authorized list
  workerKey: ""                 # create: the text of worker.key
  masterPub: ""                 # create: the text of master.pub

# Serve without keys, and the HTTP port without a token (--insecure): anyone who reaches the
# Service is an admin. Only for a closed test cluster.
insecure: false

master:
  port: 7450                    # the farm (ZeroMQ): workers and clients
  # The master's HTTP server: the web monitor, the JSON API and Prometheus /metrics
  # (--http 0.0.0.0:PORT). Off a loopback address it needs a bearer token (--http-token FILE)
  # unless `insecure`: the token file is the key `http-token` of the master's Secret.
  http:
    enabled: true
    port: 9450
    token: ""                   # keys.create: the bearer token's text (a long random string)
  # Prometheus' annotations on the pod and the Service (prometheus.io/scrape, port, path).
  metrics:
    scrape: true
    path: /metrics
  spool:
    size: 20Gi                  # scene bundles of the jobs in flight, the journal, outputs/
    storageClassName: ""        # "": the cluster's default
  # The studio's render share, where jobs write their PSDs (--output-root). Empty: the
  # spool's outputs/ folder, on the spool's volume.
  outputs:
    existingClaim: ""
    mountPath: /srv/slabfarm/outputs
  slabRows: 0                   # --slab-rows (0: the master's default)
  extraArgs: []                 # more `slabfarm master` options
  resources:
    requests: {cpu: "1", memory: 2Gi}
    limits: {memory: 8Gi}
  nodeSelector: {}
  tolerations: []

worker:
  replicas: 2
  threads: 0                    # --threads (0: one per core of the node's, or the CPU limit)
  cacheSize: ""                 # scratch for the bundle cache (emptyDir sizeLimit), e.g. 20Gi
  extraArgs: []                 # more `slabfarm worker` options
  # A worker finishes its slab on SIGTERM (the systemd unit gives 120 s too).
  terminationGracePeriodSeconds: 120
  resources:
    requests: {cpu: "4", memory: 4Gi}
    limits: {memory: 16Gi}
  # HorizontalPodAutoscaler on CPU: replaces `replicas` when enabled.
  autoscaling:
    enabled: false
    minReplicas: 1
    maxReplicas: 10
    targetCPUUtilizationPercentage: 80
  nodeSelector: {}
  tolerations: []

# The image's user (deploy/container/Dockerfile: uid/gid 7450).
podSecurityContext:
  runAsUser: 7450
  runAsGroup: 7450
  fsGroup: 7450
  runAsNonRoot: true
