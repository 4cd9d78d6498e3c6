# Example autoscaler for the workers: add workers while they are busy, remove them when the
# run ends (idle workers use no CPU). Needs the metrics server.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: bha-worker
  labels:
    app.kubernetes.io/part-of: bha
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: bha-worker
  minReplicas: 1
  maxReplicas: 32
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 120
