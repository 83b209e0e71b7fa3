# A map on Kubernetes: an Indexed Job whose pods each run one shard, on a shared volume,
# then a Job that merges the shards once they are all there.
#
#   kubectl create configmap suspviz-scenario --from-file=scenario.toml=scenarios/map_study.toml
#   kubectl apply -f deploy/k8s/map-job.yaml
#   kubectl wait --for=condition=complete job/suspviz-map-merge --timeout=24h
#
# The result is /data/recordings/map_study on the volume (NAME: the scenario's `name`; change
# RECORDING below for another scenario). The image is any image with `suspviz` on PATH and
# a POSIX shell (see README, "When one machine is not enough"). To split into more shards,
# change completions and SHARDS together (parallelism: how many pods run at once).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: suspviz-data
spec:
  accessModes: [ReadWriteMany]    # every pod writes its shard into the same folder
  resources:
    requests:
      storage: 10Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: suspviz-map
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2         # a failed shard is retried alone (Kubernetes >= 1.29)
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: suspviz:0.4.0
          # JOB_COMPLETION_INDEX (set by Kubernetes in an Indexed Job, and below) is the shard
          # number, --shard-count the Job's completions.
          command: ["suspviz", "run", "/scenario/scenario.toml", "--out", "/data/recordings", "--shard-count", "4", "--force"]
          env:
            - name: JOB_COMPLETION_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - { name: data, mountPath: /data }
            - { name: scenario, mountPath: /scenario, readOnly: true }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: suspviz-data
        - name: scenario
          configMap:
            name: suspviz-scenario
---
# The merge: waits until every shard folder is in place (a shard appears only when whole),
# then writes the folder one machine would have written.
apiVersion: batch/v1
kind: Job
metadata:
  name: suspviz-map-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      initContainers:
        - name: wait-for-shards
          image: suspviz:0.4.0
          env:
            - { name: RECORDING, value: /data/recordings/map_study }
            - { name: SHARDS, value: "4" }
          command: ["sh", "-c", "until [ \"$(ls -d \"$RECORDING\"/shards/*-of-\"$SHARDS\" 2>/dev/null | wc -l)\" -ge \"$SHARDS\" ]; do sleep 10; done"]
          volumeMounts:
            - { name: data, mountPath: /data }
      containers:
        - name: merge
          image: suspviz:0.4.0
          env:
            - { name: RECORDING, value: /data/recordings/map_study }
          command: ["sh", "-c", "exec suspviz merge \"$RECORDING\""]
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: suspviz-data
