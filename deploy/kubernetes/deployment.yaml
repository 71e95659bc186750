# The service as stateless replicas. Sizing (measured, see README "Scaling out"): ~600 MiB
# resident when idle with its two compute processes (200 MiB a process). The service reads
# the 1536Mi limit from its cgroup and gives each request up to (1536 - 600) / 2 = 468 MiB of
# working memory, estimated before any work, so that both compute processes may work at
# once within the limit. Two compute processes use up to two cores; the event loop stays
# responsive because they run at niceness +10.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: kinematics-service
  labels:
    app.kubernetes.io/name: kinematics-service
    app.kubernetes.io/component: api
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: kinematics-service
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: kinematics-service
        app.kubernetes.io/component: api
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      # Longer than the service's own graceful shutdown (KINEMATICS_SHUTDOWN_TIMEOUT, 10 s).
      terminationGracePeriodSeconds: 20
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: kinematics-service
      containers:
        - name: kinematics-service
          image: kinematics-service:0.1.0
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8000
              protocol: TCP
          env:
            - name: KINEMATICS_COMPUTE_PROCESSES
              value: "2"
            - name: KINEMATICS_MAX_IN_FLIGHT
              value: "8"
            - name: KINEMATICS_SHUTDOWN_TIMEOUT
              value: "10"
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 1536Mi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 10
            periodSeconds: 15
            timeoutSeconds: 4
            failureThreshold: 3
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 1
            failureThreshold: 60
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 64Mi
