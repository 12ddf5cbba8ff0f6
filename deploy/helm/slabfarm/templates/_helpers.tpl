{{/* Names and labels shared by the templates (docs/deploy.md "Helm"). */}}
{{- define "slabfarm.fullname" -}}
{{- printf "%s-slabfarm" .Release.Name | trunc 63 | trimSuffix "-" -}}
{{- end -}}

{{- define "slabfarm.labels" -}}
app.kubernetes.io/name: slabfarm
app.kubernetes.io/instance: {{ .Release.Name }}
app.kubernetes.io/version: {{ .Chart.AppVersion | quote }}
app.kubernetes.io/managed-by: {{ .Release.Service }}
helm.sh/chart: {{ printf "%s-%s" .Chart.Name .Chart.Version }}
{{- end -}}

{{- define "slabfarm.selector" -}}
app.kubernetes.io/name: slabfarm
app.kubernetes.io/instance: {{ .Release.Name }}
{{- end -}}

{{- define "slabfarm.image" -}}
{{ .Values.image.repository }}:{{ .Values.image.tag | default .Chart.AppVersion }}
{{- end -}}

{{- define "slabfarm.masterSecret" -}}
{{- .Values.keys.masterSecret | default (printf "%s-master-keys" (include "slabfarm.fullname" .)) -}}
{{- end -}}

{{- define "slabfarm.workerSecret" -}}
{{- .Values.keys.workerSecret | default (printf "%s-worker-keys" (include "slabfarm.fullname" .)) -}}
{{- end -}}

{{/* A master that binds every interface needs keys or insecure: say so at render time. */}}
{{- define "slabfarm.checkSecurity" -}}
{{- if not (or .Values.keys.enabled .Values.insecure) -}}
{{- fail "keys.enabled=false needs insecure=true: a master off loopback without keys lets anyone in as an admin" -}}
{{- end -}}
{{- if and .Values.keys.create (not (and .Values.keys.masterKey .Values.keys.authorized .Values.keys.workerKey .Values.keys.masterPub)) -}}
{{- fail "keys.create=true needs keys.masterKey, keys.authorized, keys.workerKey and keys.masterPub (helm --set-file keys.masterKey=master.key ...)" -}}
{{- end -}}
{{- if and .Values.keys.create .Values.master.http.enabled (not .Values.insecure) (not .Values.master.http.token) -}}
{{- fail "keys.create=true with master.http.enabled needs master.http.token (or insecure=true): the HTTP port is off loopback" -}}
{{- end -}}
{{- end -}}

{{- define "slabfarm.scrapeAnnotations" -}}
{{- if and .Values.master.http.enabled .Values.master.metrics.scrape }}
prometheus.io/scrape: "true"
prometheus.io/port: {{ .Values.master.http.port | quote }}
prometheus.io/path: {{ .Values.master.metrics.path | quote }}
{{- end }}
{{- end -}}
