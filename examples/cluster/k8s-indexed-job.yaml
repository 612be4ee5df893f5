# A dataset as a Kubernetes Indexed Job: one pod per shard, `epbr dataset run --shard K/N` with
# K = JOB_COMPLETION_INDEX (0..completions-1) and N = completions. The output volume must be
# shared by the pods (ReadWriteMany); the job file comes from a ConfigMap:
#   kubectl create configmap epbr-job --from-file=dataset.toml=examples/dataset.toml
#   kubectl apply -f examples/cluster/k8s-indexed-job.yaml
#   (when it has completed) kubectl run ... epbr dataset merge /data/out
# A pod that fails or is evicted is retried: it skips the views already complete and resumes
# the one in flight from its checkpoint (the kubelet's SIGTERM saves one).
apiVersion: batch/v1
kind: Job
metadata:
  name: epbr-dataset
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 4
  template:
    spec:
      restartPolicy: Never
      terminationGracePeriodSeconds: 120
      containers:
        - name: epbr
          image: registry.example/epbr:latest # an image with the epbr binary and the scenes
          env:
            - name: SHARDS
              value: "8" # = completions
          command: ["sh", "-c"]
          args:
            - exec epbr dataset run /job/dataset.toml --out /data/out --shard "${JOB_COMPLETION_INDEX}/${SHARDS}" -q
          resources:
            requests: { cpu: "2", memory: 4Gi }
            limits: { cpu: "2", memory: 8Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
            - { name: job, mountPath: /job }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: epbr-data }
        - name: job
          configMap: { name: epbr-job }
