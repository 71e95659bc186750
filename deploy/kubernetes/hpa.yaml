# Scale on CPU: the work is CPU-bound kinematics; 70 % of the 500m request per pod.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: kinematics-service
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: kinematics-service
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
