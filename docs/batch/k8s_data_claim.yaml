# The volume every pod of the campaign shares: ReadWriteMany, since the 16 shard pods of
# k8s_indexed_job.yaml run on different nodes and write into it at once (a storage class that
# offers RWX: NFS, CephFS, Amazon EFS, Filestore, Azure Files). Put the campaign file on it
# before the job starts, for example through a pod that mounts it:
#
#   kubectl apply -f docs/batch/k8s_data_claim.yaml
#   kubectl run rf-copy --image=busybox --restart=Never --overrides='{"spec":{"volumes":[{"name":"data","persistentVolumeClaim":{"claimName":"rotorfault-data"}}],"containers":[{"name":"rf-copy","image":"busybox","command":["sleep","600"],"volumeMounts":[{"name":"data","mountPath":"/data"}]}]}}'
#   kubectl exec rf-copy -- mkdir -p /data/campaigns
#   kubectl cp campaigns/training_grid.toml rf-copy:/data/campaigns/training_grid.toml
#   kubectl delete pod rf-copy
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rotorfault-data
spec:
  accessModes: [ReadWriteMany]
  # storageClassName: nfs-client   # one that offers ReadWriteMany on your cluster
  resources:
    requests:
      storage: 20Gi
