apiVersion: v1
kind: Service
metadata:
  name: kinematics-service
  labels:
    app.kubernetes.io/name: kinematics-service
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: kinematics-service
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
