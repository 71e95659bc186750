# A Dask cluster for workspace maps (kinematics-workspace --scheduler
# tcp://kinematics-dask-scheduler:8786), from the service's own image: one scheduler behind a
# Service, and workers (one thread each: the map's loop is compiled and single-threaded)
# that scale with their Deployment. Workers hold one dense grid per task (64 B a voxel).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: kinematics-dask-scheduler
  labels:
    app.kubernetes.io/name: kinematics-dask
    app.kubernetes.io/component: scheduler
spec:
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: kinematics-dask
      app.kubernetes.io/component: scheduler
  template:
    metadata:
      labels:
        app.kubernetes.io/name: kinematics-dask
        app.kubernetes.io/component: scheduler
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: scheduler
          image: kinematics-service:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["dask", "scheduler", "--port", "8786", "--dashboard-address", ":8787"]
          ports:
            - name: scheduler
              containerPort: 8786
              protocol: TCP
            - name: dashboard
              containerPort: 8787
              protocol: TCP
          resources:
            requests:
              cpu: 250m
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          readinessProbe:
            tcpSocket:
              port: scheduler
            periodSeconds: 5
          livenessProbe:
            tcpSocket:
              port: scheduler
            periodSeconds: 10
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 64Mi
---
apiVersion: v1
kind: Service
metadata:
  name: kinematics-dask-scheduler
  labels:
    app.kubernetes.io/name: kinematics-dask
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: kinematics-dask
    app.kubernetes.io/component: scheduler
  ports:
    - name: scheduler
      port: 8786
      targetPort: scheduler
      protocol: TCP
    - name: dashboard
      port: 8787
      targetPort: dashboard
      protocol: TCP
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: kinematics-dask-worker
  labels:
    app.kubernetes.io/name: kinematics-dask
    app.kubernetes.io/component: worker
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: kinematics-dask
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: kinematics-dask
        app.kubernetes.io/component: worker
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: worker
          image: kinematics-service:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["dask", "worker", "tcp://kinematics-dask-scheduler:8786", "--nthreads", "1",
                    "--memory-limit", "1400MiB", "--local-directory", "/tmp"]
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              cpu: "1"
              memory: 1536Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 256Mi
