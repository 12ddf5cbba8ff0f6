{{- /* The master's Service: the farm port for workers and clients, the HTTP port for the
monitor and Prometheus (annotated for annotation-based scraping). Also the StatefulSet's
governing Service. */ -}}
apiVersion: v1
kind: Service
metadata:
  name: {{ include "slabfarm.fullname" . }}-master
  labels:
    {{- include "slabfarm.labels" . | nindent 4 }}
    app.kubernetes.io/component: master
  {{- with include "slabfarm.scrapeAnnotations" . }}
  annotations:
    {{- . | trim | nindent 4 }}
  {{- end }}
spec:
  type: ClusterIP
  selector:
    {{- include "slabfarm.selector" . | nindent 4 }}
    app.kubernetes.io/component: master
  ports:
    - name: farm
      port: {{ .Values.master.port }}
      targetPort: farm
      protocol: TCP
    {{- if .Values.master.http.enabled }}
    - name: http
      port: {{ .Values.master.http.port }}
      targetPort: http
      protocol: TCP
    {{- end }}
