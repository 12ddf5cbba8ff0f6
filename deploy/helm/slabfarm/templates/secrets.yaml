{{- /* The farm's keys (values.yaml "keys"), made only with keys.create. Two Secrets: a worker's
pod mounts only its own key pair and the master's public key. */ -}}
{{- include "slabfarm.checkSecurity" . }}
{{- if and .Values.keys.enabled .Values.keys.create }}
apiVersion: v1
kind: Secret
metadata:
  name: {{ include "slabfarm.masterSecret" . }}
  labels:
    {{- include "slabfarm.labels" . | nindent 4 }}
    app.kubernetes.io/component: master
type: Opaque
data:
  master.key: {{ .Values.keys.masterKey | b64enc | quote }}
  authorized: {{ .Values.keys.authorized | b64enc | quote }}
  {{- if .Values.master.http.token }}
  http-token: {{ .Values.master.http.token | b64enc | quote }}
  {{- end }}
---
apiVersion: v1
kind: Secret
metadata:
  name: {{ include "slabfarm.workerSecret" . }}
  labels:
    {{- include "slabfarm.labels" . | nindent 4 }}
    app.kubernetes.io/component: worker
type: Opaque
data:
  worker.key: {{ .Values.keys.workerKey | b64enc | quote }}
  master.pub: {{ .Values.keys.masterPub | b64enc | quote }}
{{- end }}
