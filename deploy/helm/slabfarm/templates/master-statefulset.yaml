{{- /* The master: one pod (the farm has one master), its spool on a PersistentVolumeClaim so
scene bundles and the journal survive a restart (the journal resumes jobs), configured through
the image's entrypoint environment (deploy/container/entrypoint.sh). */ -}}
{{- $keys := "/etc/slabfarm/keys" }}
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: {{ include "slabfarm.fullname" . }}-master
  labels:
    {{- include "slabfarm.labels" . | nindent 4 }}
    app.kubernetes.io/component: master
spec:
  replicas: 1
  serviceName: {{ include "slabfarm.fullname" . }}-master
  selector:
    matchLabels:
      {{- include "slabfarm.selector" . | nindent 6 }}
      app.kubernetes.io/component: master
  template:
    metadata:
      labels:
        {{- include "slabfarm.selector" . | nindent 8 }}
        app.kubernetes.io/component: master
      {{- with include "slabfarm.scrapeAnnotations" . }}
      annotations:
        {{- . | trim | nindent 8 }}
      {{- end }}
    spec:
      securityContext:
        {{- toYaml .Values.podSecurityContext | nindent 8 }}
      {{- with .Values.master.nodeSelector }}
      nodeSelector:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      {{- with .Values.master.tolerations }}
      tolerations:
        {{- toYaml . | nindent 8 }}
      {{- end }}
      containers:
        - name: master
          image: {{ include "slabfarm.image" . }}
          imagePullPolicy: {{ .Values.image.pullPolicy }}
          args:
            - master
            {{- if .Values.master.slabRows }}
            - --slab-rows
            - {{ .Values.master.slabRows | quote }}
            {{- end }}
            {{- range .Values.master.extraArgs }}
            - {{ . | quote }}
            {{- end }}
          env:
            - name: SLABFARM_BIND
              value: "tcp://0.0.0.0:{{ .Values.master.port }}"
            - name: SLABFARM_SPOOL
              value: /var/lib/slabfarm/spool
            {{- if .Values.master.outputs.existingClaim }}
            - name: SLABFARM_OUTPUT_ROOT
              value: {{ .Values.master.outputs.mountPath | quote }}
            {{- end }}
            {{- if .Values.keys.enabled }}
            - name: SLABFARM_KEY
              value: {{ $keys }}/master.key
            - name: SLABFARM_AUTHORIZED
              value: {{ $keys }}/authorized
            {{- end }}
            {{- if .Values.master.http.enabled }}
            - name: SLABFARM_HTTP
              value: "0.0.0.0:{{ .Values.master.http.port }}"
            {{- if and .Values.keys.enabled (not .Values.insecure) }}
            - name: SLABFARM_HTTP_TOKEN
              value: {{ $keys }}/http-token
            {{- end }}
            {{- end }}
            {{- if .Values.insecure }}
            - name: SLABFARM_INSECURE
              value: "1"
            {{- end }}
          ports:
            - name: farm
              containerPort: {{ .Values.master.port }}
              protocol: TCP
            {{- if .Values.master.http.enabled }}
            - name: http
              containerPort: {{ .Values.master.http.port }}
              protocol: TCP
            {{- end }}
          # The farm port accepts TCP once the master's loop runs (the ZeroMQ handshake is
          # the workers'; a probe's bare connection is dropped without harm).
          startupProbe:
            tcpSocket: {port: farm}
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            tcpSocket: {port: farm}
            periodSeconds: 10
          livenessProbe:
            tcpSocket: {port: farm}
            periodSeconds: 20
            failureThreshold: 3
          resources:
            {{- toYaml .Values.master.resources | nindent 12 }}
          volumeMounts:
            - name: spool
              mountPath: /var/lib/slabfarm
            {{- if .Values.keys.enabled }}
            - name: keys
              mountPath: {{ $keys }}
              readOnly: true
            {{- end }}
            {{- if .Values.master.outputs.existingClaim }}
            - name: outputs
              mountPath: {{ .Values.master.outputs.mountPath }}
            {{- end }}
      volumes:
        {{- if .Values.keys.enabled }}
        - name: keys
          secret:
            secretName: {{ include "slabfarm.masterSecret" . }}
            defaultMode: 0440  # read by the pod's group (fsGroup), not the world
        {{- end }}
        {{- if .Values.master.outputs.existingClaim }}
        - name: outputs
          persistentVolumeClaim:
            claimName: {{ .Values.master.outputs.existingClaim }}
        {{- end }}
  volumeClaimTemplates:
    - metadata:
        name: spool
        labels:
          {{- include "slabfarm.selector" . | nindent 10 }}
          app.kubernetes.io/component: master
      spec:
        accessModes: [ReadWriteOnce]
        {{- if .Values.master.spool.storageClassName }}
        storageClassName: {{ .Values.master.spool.storageClassName }}
        {{- end }}
        resources:
          requests:
            storage: {{ .Values.master.spool.size }}
