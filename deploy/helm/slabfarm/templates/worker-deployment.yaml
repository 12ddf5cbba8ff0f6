{{- /* The workers: interchangeable pods pulling slabs from the master's Service (scale with
worker.replicas or the HPA). The bundle cache is scratch (emptyDir): a new pod fetches what it
needs. Each pod's name is its worker id in `slabfarm workers`. */ -}}
{{- $keys := "/etc/slabfarm/keys" }}
apiVersion: apps/v1
kind: Deployment
metadata:
  name: {{ include "slabfarm.fullname" . }}-worker
  labels:
    {{- include "slabfarm.labels" . | nindent 4 }}
    app.kubernetes.io/component: worker
spec:
  {{- if not .Values.worker.autoscaling.enabled }}
  replicas: {{ .Values.worker.replicas }}
  {{- end }}
  selector:
    matchLabels:
      {{- include "slabfarm.selector" . | nindent 6 }}
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        {{- include "slabfarm.selector" . | nindent 8 }}
        app.kubernetes.io/component: worker
    spec:
      securityContext:
        {{- toYaml .Values.podSecurityContext | nindent 8 }}
      terminationGracePeriodSeconds: {{ .Values.worker.terminationGracePeriodSeconds }}
      {{- with .Values.worker.nodeSelector }}
      nodeSelector:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with .Values.worker.tolerations }}
      tolerations:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      containers:
        - name: worker
          image: {{ include "slabfarm.image" . }}
          imagePullPolicy: {{ .Values.image.pullPolicy }}
          args:
            - worker
            {{- range .Values.worker.extraArgs }}
            - {{ . | quote }}
            {{- end }}
          env:
            - name: SLABFARM_MASTER
              value: "tcp://{{ include "slabfarm.fullname" . }}-master:{{ .Values.master.port }}"
            - name: SLABFARM_WORKER_ID
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
            {{- if .Values.worker.threads }}
            - name: SLABFARM_THREADS
              value: {{ .Values.worker.threads | quote }}
            {{- end }}
            - name: SLABFARM_CACHE
              value: /var/cache/slabfarm/bundles
            {{- if .Values.keys.enabled }}
            - name: SLABFARM_KEY
              value: {{ $keys }}/worker.key
            - name: SLABFARM_MASTER_KEY
              value: {{ $keys }}/master.pub
            {{- end }}
          # No port to probe: a worker only connects out. The master marks a silent worker
          # dead after 3 s and re-queues its slab; a worker that cannot reach the master
          # retries forever (1 s doubling to 32 s), so the pod needs no liveness restart. The
          # startup probe checks that the binary and its libraries load in this image.
          startupProbe:
            exec:
              command: [/usr/bin/slabfarm, --version]
            periodSeconds: 5
            failureThreshold: 6
          resources:
            {{- toYaml .Values.worker.resources | nindent 12 }}
          volumeMounts:
            - name: cache
              mountPath: /var/cache/slabfarm
            {{- if .Values.keys.enabled }}
            - name: keys
              mountPath: {{ $keys }}
              readOnly: true
            {{- end }}
      volumes:
        - name: cache
          emptyDir:
            {{- if .Values.worker.cacheSize }}
            sizeLimit: {{ .Values.worker.cacheSize }}
            {{- end }}
        {{- if .Values.keys.enabled }}
        - name: keys
          secret:
            secretName: {{ include "slabfarm.workerSecret" . }}
            defaultMode: 0440  # read by the pod's group (fsGroup), not the world
        {{- end }}
