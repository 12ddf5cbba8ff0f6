apiVersion: v2
name: slabfarm
description: >-
  slabfarm render farm: the master as a StatefulSet (spool on a volume, farm and metrics ports
  behind a Service) and the workers as a Deployment (docs/deploy.md).
type: application
version: 0.1.0
appVersion: "0.1.0"
home: https://example.invalid/slabfarm
keywords: [render, farm, psd]
