# A rotorfault campaign as a Kubernetes Indexed Job: 16 pods, shard i in pod i, all writing to
# one shared volume. The shard index comes from JOB_COMPLETION_INDEX (set by Kubernetes for
# completionMode: Indexed); the shard count is given with --shard-count and must equal
# `completions`. A replacement pod for the same index (which may run beside the old one) writes
# the same files, and --resume keeps the complete ones. The volume is the ReadWriteMany claim
# of k8s_data_claim.yaml, with the campaign file already on it (see there).
#
#   kubectl apply -f docs/batch/k8s_data_claim.yaml      # once; then copy the campaign onto it
#   kubectl apply -f docs/batch/k8s_indexed_job.yaml
#   kubectl wait --for=condition=complete job/rotorfault-training-grid --timeout=2h
#   kubectl apply -f docs/batch/k8s_finalize_job.yaml    # mounts the same claim
apiVersion: batch/v1
kind: Job
metadata:
  name: rotorfault-training-grid
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimitPerIndex: 3
  # Exit 2 (configuration error) will not succeed on retry; 3 (I/O) may.
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes:
          operator: In
          values: [2]
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: rotorfault
          image: registry.example.org/rotorfault:latest   # an image with the rotorfault binary
          command: ["/bin/sh", "-c"]
          # Exit 1 means the shard is complete with some cases recorded as not converged.
          args:
            - >-
              rotorfault run /data/campaigns/training_grid.toml --out /data/out
              --shard-count 16 --jobs 2 --resume --progress log;
              code=$?; [ $code -eq 1 ] && exit 0; exit $code
          resources:
            requests: { cpu: "2", memory: 1Gi }
            limits: { memory: 2Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: rotorfault-data
